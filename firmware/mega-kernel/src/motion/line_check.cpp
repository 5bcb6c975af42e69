// The dense check of a line's path: runs of held (or slid) psi in fixed point (about 0.1 ms a
// point on the AVR), the nearest solution of the type where even that fails.
#include "motion/line_check.h"

#include <math.h>

#include "board/system.h"
#include "motion/line_ik.h"
#include "motion/planner.h"

namespace redarm {
namespace motion {

using proto::Err;

// Out of line: its locals are on the stack only while it runs, not under a G0's IK (LTO
// folded them into plan_move's frame: 72 bytes more of the deepest stack).
__attribute__((noinline)) Err check_line_path(const kin::Pose& start, const kin::Pose& end,
                                              bool has_phi, kin::SolutionType type,
                                              const kin::Joints& q0) {
  const float dx = end.x_mm - start.x_mm, dy = end.y_mm - start.y_mm;
  const float dphi = has_phi ? kin::wrap_angle(end.phi_rad - start.phi_rad) : 0.0f;
  float n_f = ceilf(sqrtf(dx * dx + dy * dy) / kLinePathStepMm);
  const float n_phi = ceilf(fabsf(dphi) / kLinePathStepRad);
  if (n_phi > n_f) n_f = n_phi;
  if (!(n_f >= 1.0f)) n_f = 1.0f;  // NaN too: the points then fail as bad input
  if (n_f > kLinePathPointsMax) n_f = kLinePathPointsMax;
  const kin::LinePoints line = {start.x_mm, start.y_mm, end.x_mm, end.y_mm,
                                has_phi,    start.phi_rad, dphi, (uint16_t)n_f};
  kin::Joints prev = q0;
  for (uint16_t k = 1; k <= line.n;) {
    uint16_t next;
    kin::Joints reached;
    const kin::IkStatus run =
        kin::held_psi_run_fast(kin::default_arm(), line, k, prev, type, &next, &reached);
    if (run == kin::IkStatus::Aborted || run == kin::IkStatus::InvalidInput) return ik_error(run);
    if (next > k) {
      prev = reached;
      if (!has_phi) prev.rad[3] = wrist_for_phi(start.phi_rad, reached);
    }
    if (run == kin::IkStatus::Ok) break;
    // Point `next`: psi neither holds nor slides there; the nearest of the type, as the
    // executor's step then takes.
    if (kin::ik_abort_requested()) return Err::aborted;
    const float s = next * (1.0f / line.n);
    const float phi = has_phi ? kin::wrap_angle(start.phi_rad + dphi * s) : start.phi_rad;
    kin::Joints q;
    const kin::IkStatus st = line_step_nearest(start.x_mm + dx * s, start.y_mm + dy * s, has_phi,
                                               phi, type, prev, &q);
    if (st != kin::IkStatus::Ok) return ik_error(st);
    prev = q;
    k = (uint16_t)(next + 1);
    board::watchdog_kick();
  }
  return Err::Ok;
}

}  // namespace motion
}  // namespace redarm
