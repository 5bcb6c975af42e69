// Solution selection: the entry points, input checks and the global search over the intervals.
#include "kinematics/ik_select.h"

namespace redarm {
namespace kin {
namespace detail {

float eval_at(const SelectCtx& ctx, float psi_rad, float cos_psi, float sin_psi, Elbow elbow,
              TypeMask types, Joints* q) {
  if (!solve_at_dir(*ctx.arm, ctx.wx_mm, ctx.wy_mm, psi_rad, cos_psi, sin_psi, elbow, q))
    return -1.0f;
  q->rad[3] = ctx.has_phi ? wrap_angle(ctx.phi_rad - psi_rad) : ctx.current.rad[3];
  if (!within_limits(*ctx.arm, *q) || !(types & type_bit(classify(*q)))) return -1.0f;
  return joint_distance(*q, ctx.current);
}

void psi_window(const SelectCtx& ctx, float* lo, float* hi) {
  const ArmModel& arm = *ctx.arm;
  if (!ctx.has_phi || arm.max_rad[3] - arm.min_rad[3] >= kTwoPi) {
    *lo = -kPi;
    *hi = kPi;
    return;
  }
  *lo = wrap_angle(ctx.phi_rad - arm.max_rad[3]);
  *hi = *lo + (arm.max_rad[3] - arm.min_rad[3]);
}

namespace {

float circle_distance(float a, float b) { return fabs(wrap_angle(a - b)); }

struct Best {
  float cost;
  Joints q;
};

// Every solution costs at least |dpsi| (the angles sum to psi): a psi that far from the
// current one cannot beat the best so far and is skipped before any trigonometry.
// Golden section must not prune (a pruned point would mislead its comparisons).
float eval_psi(const SelectCtx& ctx, float psi, Elbow e, TypeMask types, Best* best,
               bool prune = true) {
  if (prune && circle_distance(psi, ctx.psi_cur_rad) >= best->cost) return 1e30f;
  // Polled at every evaluation (~1 ms on the AVR): a golden section's twenty would go by
  // without a poll while jogs wait on them (kernel.cpp, run_due_jog_within_ik).
  if (aborted()) return 1e30f;
  Joints q;
  const float c = eval_at(ctx, psi, cos(psi), sin(psi), e, types, &q);
  if (c >= 0.0f && c < best->cost) {
    best->cost = c;
    best->q = q;
  }
  return c < 0.0f ? 1e30f : c;
}

constexpr int kGrid = 64;

void golden(const SelectCtx& ctx, float a, float b, Elbow e, TypeMask types, Best* best) {
  const float da = circle_distance(a, ctx.psi_cur_rad), db = circle_distance(b, ctx.psi_cur_rad);
  const bool inside = circle_distance(wrap_angle(0.5f * (a + b)), ctx.psi_cur_rad) < 0.5f * (b - a);
  if (!inside && (da < db ? da : db) >= best->cost) return;  // the bracket cannot do better
  const float g = 0.381966f;
  float x1 = a + g * (b - a), x2 = b - g * (b - a);
  float f1 = eval_psi(ctx, x1, e, types, best, false), f2 = eval_psi(ctx, x2, e, types, best, false);
  for (int it = 0; it < 20 && b - a > 1e-5f; ++it) {
    if (f1 < f2) {
      b = x2, x2 = x1, f2 = f1;
      x1 = a + g * (b - a);
      f1 = eval_psi(ctx, x1, e, types, best, false);
    } else {
      a = x1, x1 = x2, f1 = f2;
      x2 = b - g * (b - a);
      f2 = eval_psi(ctx, x2, e, types, best, false);
    }
  }
}

// Least cost over [lo, hi] of one type: a grid, then golden section about its best point.
// Every solution costs at least |dpsi| (the angles sum to psi): pieces that cannot beat the
// best so far are skipped before any trigonometry.
// Out of line (as search_pieces): its arrays are then not on the stack while feasible_psi_123,
// the deepest float code, runs (on the AVR the frames once added up to 2 KB).
__attribute__((noinline)) void search_piece(const SelectCtx& ctx, float lo, float hi,
                                            SolutionType t, Best* best) {
  const float dist_lo = circle_distance(lo, ctx.psi_cur_rad);
  const float dist_hi = circle_distance(hi, ctx.psi_cur_rad);
  const bool inside = circle_distance(wrap_angle(0.5f * (lo + hi)), ctx.psi_cur_rad) <
                      0.5f * (hi - lo);
  const float bound = inside ? 0.0f : (dist_lo < dist_hi ? dist_lo : dist_hi);
  if (bound >= best->cost) return;
  const Elbow e = ((uint8_t)t & 2) ? Elbow::L : Elbow::R;
  const TypeMask types = type_bit(t);
  float margin = 1e-5f;
  if (hi - lo < 4.0f * margin) margin = 0.25f * (hi - lo);
  lo += margin;  // the ends are limits: stay inside so rounding cannot step over one
  hi -= margin;
  int n = (int)((hi - lo) / 0.05f) + 2;
  if (n > kGrid) n = kGrid;
  const float step = n > 1 ? (hi - lo) / (float)(n - 1) : 0.0f;
  float f[kGrid];
  bool taken[kGrid];
  for (int i = 0; i < n; ++i) taken[i] = false;
  for (int i = 0; i < n; ++i) {
    if (aborted()) return;  // the caller sees it and says Aborted
    f[i] = eval_psi(ctx, lo + step * (float)i, e, types, best);
  }
  // The current psi, when inside, is where a small move usually lands: refine about it too.
  for (int k = -1; k <= 1; ++k) {
    const float p = ctx.psi_cur_rad + (float)k * kTwoPi;
    if (p > lo && p < hi) {
      eval_psi(ctx, p, e, types, best);
      golden(ctx, p - step < lo ? lo : p - step, p + step > hi ? hi : p + step, e, types, best);
    }
  }
  // Golden section about each of the grid's best local minima (the cost is not convex).
  for (int round = 0; round < 3; ++round) {
    int at = -1;
    for (int i = 0; i < n; ++i) {
      const bool local = (i == 0 || f[i] <= f[i - 1]) && (i == n - 1 || f[i] <= f[i + 1]);
      if (local && !taken[i] && f[i] < 1e30f && (at < 0 || f[i] < f[at])) at = i;
    }
    if (at < 0) return;
    const float centre = lo + step * (float)at;
    taken[at] = true;
    golden(ctx, centre - step < lo ? lo : centre - step, centre + step > hi ? hi : centre + step,
           e, types, best);
  }
}

// The pieces (type x interval x window), searched in order of their lower bound.
__attribute__((noinline)) void search_pieces(const SelectCtx& ctx, const PsiIntervals& iv,
                                             float wlo, float whi, Best* best, bool* any_type,
                                             bool* any_phi) {
  struct Piece {
    float lo, hi, bound;
    uint8_t type;
  };
  Piece pieces[24];
  int np = 0;
  for (int t = 0; t < 4; ++t) {
    if (!(ctx.allowed & (1u << t))) continue;
    for (int i = 0; i < iv.count[t]; ++i) {
      *any_type = true;
      const Interval& it = iv.items[t][i];
      for (int k = -1; k <= 1; ++k) {  // the window, shifted by a turn, against [from, to]
        const float lo = wlo + (float)k * kTwoPi, hi = whi + (float)k * kTwoPi;
        const float a = it.from_rad > lo ? it.from_rad : lo;
        const float b = it.to_rad < hi ? it.to_rad : hi;
        if (!(b >= a)) continue;
        *any_phi = true;
        if (np == 24) continue;  // cannot happen: 4 types x 4 intervals, one window cut each
        const float da = circle_distance(a, ctx.psi_cur_rad), db = circle_distance(b, ctx.psi_cur_rad);
        const bool inside = circle_distance(wrap_angle(0.5f * (a + b)), ctx.psi_cur_rad) < 0.5f * (b - a);
        Piece pc = {a, b, inside ? 0.0f : (da < db ? da : db), (uint8_t)t};
        int j = np++;
        for (; j > 0 && pieces[j - 1].bound > pc.bound; --j) pieces[j] = pieces[j - 1];
        pieces[j] = pc;
      }
    }
  }
  for (int i = 0; i < np; ++i) {
    const Piece& pc = pieces[i];
    if (aborted()) break;
    if (pc.bound >= best->cost) break;  // sorted: no later piece can do better either
    const Elbow e = (pc.type & 2) ? Elbow::L : Elbow::R;
    if (pc.hi > pc.lo) search_piece(ctx, pc.lo, pc.hi, (SolutionType)pc.type, best);
    else eval_psi(ctx, pc.lo, e, type_bit((SolutionType)pc.type), best);  // isolated point
  }
}

}  // namespace

void select_global(const SelectCtx& ctx, IkResult* out) {
  PsiIntervals iv;
  const IkStatus s = feasible_psi_123(*ctx.arm, ctx.wx_mm, ctx.wy_mm, &iv);
  if (s != IkStatus::Ok) {
    out->status = s;
    return;
  }
  float wlo, whi;
  psi_window(ctx, &wlo, &whi);
  Best best;
  best.cost = 1e30f;
  // Seed: psi held on both elbows, often nearly the answer; its cost prunes the search.
  float seed = ctx.psi_cur_rad;
  if (ctx.has_phi && whi - wlo < kTwoPi) {
    const float d = wrap_angle(seed - wlo) < 0.0f ? wrap_angle(seed - wlo) + kTwoPi : wrap_angle(seed - wlo);
    if (d > whi - wlo) seed = (d - (whi - wlo)) < (kTwoPi - d) ? wrap_angle(whi) : wrap_angle(wlo);
  }
  for (int e = 0; e < 2; ++e) eval_psi(ctx, seed, (Elbow)e, ctx.allowed, &best);
  bool any_type = false, any_phi = false;
  search_pieces(ctx, iv, wlo, whi, &best, &any_type, &any_phi);
  if (aborted()) {
    out->status = IkStatus::Aborted;
  } else if (best.cost < 1e30f) {
    out->status = IkStatus::Ok;
    out->q = best.q;
    out->type = classify(best.q);
  } else {
    out->status = !any_type  ? IkStatus::NoSolutionOfType
                  : !any_phi ? IkStatus::OrientationOutOfLimits
                             : IkStatus::OutOfLimits;
  }
}

}  // namespace detail

namespace detail {

void hold_current(const ArmModel& arm, const Joints& current, IkResult* out) {
  out->q = current;
  const float t4 = current.rad[3];
  if (detail::finite_f(t4)) {  // theta4 kept: clamp it, the arm never leaves its limits
    out->q.rad[3] = t4 < arm.min_rad[3] ? arm.min_rad[3] : t4 > arm.max_rad[3] ? arm.max_rad[3] : t4;
  }
  out->type = classify(current);
}

bool prepare(const ArmModel& arm, const IkRequest& req, const Joints& current, SelectCtx* ctx,
             IkResult* out, bool check_arm) {
  hold_current(arm, current, out);
  out->status = IkStatus::InvalidInput;
  bool ok = (!check_arm || detail::arm_valid(arm)) && detail::finite_f(req.x_mm) && detail::finite_f(req.y_mm) &&
            (!req.has_phi || detail::finite_f(req.phi_rad)) && (req.allowed & kAllTypes) &&
            !(req.allowed & ~kAllTypes);
  for (int i = 0; i < kJointCount; ++i) ok = ok && detail::finite_f(current.rad[i]);
  if (!ok) return false;
  ctx->arm = &arm;
  detail::wrist_target(arm, req.x_mm, req.y_mm, req.has_phi, req.phi_rad, &ctx->wx_mm, &ctx->wy_mm);
  ctx->has_phi = req.has_phi;
  ctx->phi_rad = req.phi_rad;
  ctx->allowed = req.allowed;
  ctx->current = out->q;
  ctx->psi_cur_rad = wrap_angle(current.rad[0] + current.rad[1] + current.rad[2]);
  return true;
}

}  // namespace detail

IkResult solve_nearest(const ArmModel& arm, const IkRequest& req, const Joints& current) {
  detail::abort_reset();
  IkResult out;
  detail::SelectCtx ctx;
  if (!detail::prepare(arm, req, current, &ctx, &out)) return out;
  // Polled between the paths (each a few ms of float work on the AVR without a poll of its
  // own): the kernel sends a line's due jogs from a planner's polls, and a gap of 5.3 ms
  // here made them up to 3 ms late while a refused G1 was planned.
  if (!detail::aborted() && detail::select_track(ctx, &out)) return out;
  if (!detail::aborted() && detail::select_local(ctx, &out)) return out;
  if (detail::aborted()) out.status = IkStatus::Aborted;  // the global path's setup: 1.9 ms
  else detail::select_global(ctx, &out);
  if (out.status != IkStatus::Ok) out.q = ctx.current;
  return out;
}

IkResult solve_nearest_global(const ArmModel& arm, const IkRequest& req, const Joints& current) {
  detail::abort_reset();
  IkResult out;
  detail::SelectCtx ctx;
  if (!detail::prepare(arm, req, current, &ctx, &out)) return out;
  detail::select_global(ctx, &out);
  if (out.status != IkStatus::Ok) out.q = ctx.current;
  return out;
}

}  // namespace kin
}  // namespace redarm
