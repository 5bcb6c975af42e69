// solve_nearest_fast: the fixed-point search (ik_fast.cpp), and the float selector when that
// finds nothing; the search's statistics.
#include "kinematics/ik_fast.h"

#include "kinematics/ik_select.h"

namespace redarm {
namespace kin {

FastIkStats& fast_ik_stats() {
  static FastIkStats stats;
  return stats;
}

void prepare_fast_ik(const ArmModel& arm) { (void)fast::prepared_arm(arm); }

namespace {

// Nothing found by the bounded search, bad input, or an arm it cannot hold: the float
// selector (which says why), the preferred types first. Out of line, as fast::solve: the
// requests and context here are not on the stack while that search runs, nor its
// locals while the float selector does (the deepest float code).
__attribute__((noinline)) void fall_back(const ArmModel& arm, const IkRequest& req,
                                         const Joints& current, TypeMask prefer, IkResult* out) {
  ++fast_ik_stats().fallbacks;
  if (detail::aborted()) {  // nothing moves: q is the current pose, theta4 clamped
    // (not all of detail::prepare: its checks of the arm and input are float work on the
    // way out of an IK that `!` stops)
    detail::hold_current(arm, current, out);
    out->status = IkStatus::Aborted;
    return;
  }
  const TypeMask first = prefer & req.allowed;
  if (first && first != req.allowed) {
    IkRequest r = req;
    r.allowed = first;
    *out = solve_nearest(arm, r, current);
    if (out->status == IkStatus::Ok || out->status == IkStatus::Aborted) return;
  }
  *out = solve_nearest(arm, req, current);
}

}  // namespace

// Out of line (LTO would fold it into its callers): the firmware bench times it by its symbol.
__attribute__((noinline)) IkResult solve_nearest_fast(const ArmModel& arm, const IkRequest& req,
                                                      const Joints& current, TypeMask prefer) {
  IkResult out;
  ++fast_ik_stats().calls;
  detail::abort_reset();
  if (!fast::solve(arm, req, current, prefer, &out)) fall_back(arm, req, current, prefer, &out);
  return out;
}

}  // namespace kin
}  // namespace redarm
