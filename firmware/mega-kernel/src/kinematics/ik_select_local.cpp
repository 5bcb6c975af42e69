// The selector's fast path: keep psi, one first-order L1 step along the self-motion, a proof.
//
// Cost on the AVR: sin and cos of psi once, two two-link solves (two atan2 each) and some
// hundred float operations; no sampling and no search. Why it is right: at a fixed wrist the
// arm moves on a one-parameter family theta(psi) with tangent n = d theta / d psi, so near the
// current psi the cost sum |d_i + n_i dpsi| is a convex piecewise linear function whose least
// value lies on a breakpoint (one joint left where it is) or on a linearised limit.
#include "kinematics/ik_select.h"

namespace redarm {
namespace kin {
namespace detail {

namespace {

constexpr float kTrustRad = 0.2f;  // how far in psi the linear model is trusted

// cos and sin of a small angle by their series (|x| <= kTrustRad: error below 1e-9).
void small_sincos(float x, float* c, float* s) {
  const float x2 = x * x;
  *c = 1.0f - x2 * (0.5f - x2 * (1.0f / 24.0f - x2 * (1.0f / 720.0f)));
  *s = x * (1.0f - x2 * (1.0f / 6.0f - x2 * (1.0f / 120.0f - x2 * (1.0f / 5040.0f))));
}

// Narrows [lo, hi] to the d with min <= v + n d <= max.
void bound(float v, float n, float min, float max, float* lo, float* hi) {
  if (n > 1e-6f) {
    const float a = (min - v) / n, b = (max - v) / n;
    if (a > *lo) *lo = a;
    if (b < *hi) *hi = b;
  } else if (n < -1e-6f) {
    const float a = (max - v) / n, b = (min - v) / n;
    if (a > *lo) *lo = a;
    if (b < *hi) *hi = b;
  } else if (v < min || v > max) {
    *lo = 1.0f;  // empty
    *hi = -1.0f;
  }
}

// Brings psi into the window [lo, hi] (hi - lo < 2 pi) along the shorter way round.
float clamp_to_window(float psi, float lo, float hi) {
  const float d = wrap_angle(psi - lo) + (wrap_angle(psi - lo) < 0.0f ? kTwoPi : 0.0f);
  if (d <= hi - lo) return wrap_angle(lo + d);
  return (d - (hi - lo)) < (kTwoPi - d) ? wrap_angle(hi) : wrap_angle(lo);
}

// The arm at one psi of the current elbow: its joints, the self-motion tangent and c2.
struct Model {
  float q[4], n[4];
  float c2;
};

bool model_at(const SelectCtx& ctx, float psi, float c0, float s0, Elbow e, Model* m) {
  const ArmModel& arm = *ctx.arm;
  const float l1 = arm.link_mm[0], l2 = arm.link_mm[1], l3 = arm.link_mm[2];
  const float p2x = ctx.wx_mm - l3 * c0, p2y = ctx.wy_mm - l3 * s0;
  TwoLink tl;
  if (!two_link(arm, p2x, p2y, e, &tl)) return false;
  // Self-motion tangent: sum of theta_i' = 1 and the wrist fixed, i.e.
  // a P2 + b (P2 - J2) = -l3 u(psi) for (theta1', theta2') = (a, b); det = l1 l2 sin theta2.
  const float ex = p2x - tl.j2x_mm, ey = p2y - tl.j2y_mm;
  const float det = p2x * ey - p2y * ex;
  if (!(fabs(det) > 1e-3f * l1 * l2)) return false;  // nearly stretched: let the search decide
  const float rx = -l3 * c0, ry = -l3 * s0;
  const float na = (rx * ey - ry * ex) / det, nb = (p2x * ry - p2y * rx) / det;
  m->n[0] = na;
  m->n[1] = nb;
  m->n[2] = 1.0f - na - nb;
  m->n[3] = ctx.has_phi ? -1.0f : 0.0f;
  m->q[0] = tl.t1_rad;
  m->q[1] = tl.t2_rad;
  m->q[2] = wrap_angle(psi - tl.t1_rad - tl.t2_rad);
  m->q[3] = ctx.has_phi ? wrap_angle(ctx.phi_rad - psi) : ctx.current.rad[3];
  m->c2 = (p2x * p2x + p2y * p2y - l1 * l1 - l2 * l2) / (2.0f * l1 * l2);
  return true;
}

// The step in psi that minimises the linearised cost within [lo, hi], the linearised limits
// and the allowed sign of theta3.
float l1_step(const SelectCtx& ctx, const Model& m, bool r3_ok, bool l3_ok, float lo, float hi,
              bool* feasible, float* gain) {
  const ArmModel& arm = *ctx.arm;
  for (int i = 0; i < kJointCount; ++i) bound(m.q[i], m.n[i], arm.min_rad[i], arm.max_rad[i], &lo, &hi);
  if (!r3_ok) bound(m.q[2], m.n[2], -kPi, -1e-6f, &lo, &hi);  // theta3 < 0 only
  if (!l3_ok) bound(m.q[2], m.n[2], 0.0f, kPi, &lo, &hi);     // theta3 >= 0 only
  *feasible = lo <= hi;
  *gain = 0.0f;
  if (!*feasible) return 0.0f;
  // The least of a convex piecewise linear function: at an end or at a breakpoint.
  float d[4], cand[7];
  int nc = 0;
  cand[nc++] = lo;
  cand[nc++] = hi;
  if (lo < 0.0f && hi > 0.0f) cand[nc++] = 0.0f;
  for (int i = 0; i < kJointCount; ++i) {
    d[i] = m.q[i] - ctx.current.rad[i];
    if (m.n[i] > 1e-6f || m.n[i] < -1e-6f) {
      const float b = -d[i] / m.n[i];
      if (b > lo && b < hi) cand[nc++] = b;
    }
  }
  float delta = 0.0f, g_best = 1e30f, g_zero = 0.0f;
  for (int i = 0; i < kJointCount; ++i) g_zero += fabs(d[i]);
  for (int k = 0; k < nc; ++k) {
    float g = 0.0f;
    for (int i = 0; i < kJointCount; ++i) g += fabs(d[i] + m.n[i] * cand[k]);
    if (g < g_best - 1e-7f) g_best = g, delta = cand[k];
  }
  *gain = g_zero - g_best;  // negative when psi must move to satisfy a limit
  return delta;
}

}  // namespace

// Out of line: solve_nearest's frame then holds none of its locals while the global path runs.
__attribute__((noinline)) bool select_local(const SelectCtx& ctx, IkResult* out) {
  const Joints& cur = ctx.current;
  const Elbow e = cur.rad[1] < 0.0f ? Elbow::L : Elbow::R;
  const SolutionType t_r3 = e == Elbow::R ? SolutionType::RR : SolutionType::LR;
  const SolutionType t_l3 = e == Elbow::R ? SolutionType::RL : SolutionType::LL;
  const TypeMask mask = ctx.allowed & (type_bit(t_r3) | type_bit(t_l3));
  if (!mask) return false;
  const bool r3_ok = mask & type_bit(t_r3), l3_ok = mask & type_bit(t_l3);

  float psi0 = ctx.psi_cur_rad;
  if (ctx.has_phi) {
    float lo, hi;
    psi_window(ctx, &lo, &hi);
    if (hi - lo < kTwoPi) psi0 = clamp_to_window(psi0, lo, hi);
  }
  const float c0 = cos(psi0), s0 = sin(psi0);
  Model m, first;
  if (!model_at(ctx, psi0, c0, s0, e, &m)) return false;
  first = m;
  // A few Newton-like steps: the model is re-linearised at each exact solution, so the
  // curvature of theta(psi) cannot mislead it; converged means the last step was nil.
  float total = 0.0f;
  bool converged = false;
  for (int it = 0; it < 4; ++it) {
    if (aborted()) return false;  // each step is about 1 ms of float work on the AVR
    bool feasible;
    float gain = 0.0f;
    const float delta =
        l1_step(ctx, m, r3_ok, l3_ok, -kTrustRad - total, kTrustRad - total, &feasible, &gain);
    if (!feasible) return false;
    // Converged: no step, or one that gains nothing measurable (float noise in a breakpoint
    // whose tangent component is small would otherwise keep it moving).
    if (fabs(delta) < 1e-5f || (gain >= 0.0f && gain < 2e-6f)) {
      converged = true;
      break;
    }
    total += delta;
    float c, s;
    small_sincos(total, &c, &s);
    if (!model_at(ctx, wrap_angle(psi0 + total), c0 * c - s0 * s, s0 * c + c0 * s, e, &m)) return false;
  }
  if (!converged) return false;
  Joints q;
  for (int i = 0; i < kJointCount; ++i) q.rad[i] = m.q[i];
  if (!within_limits(*ctx.arm, q) || !(mask & type_bit(classify(q)))) return false;
  const float cost = joint_distance(q, cur);
  // Proof of nearness: any other solution has cost >= |its psi - current psi|, so only psi
  // within `cost` of the current one compete, and they lie where the model is trusted (mild
  // curvature, away from the reach edges where theta2' grows without bound); one of the other
  // elbow moves theta2 across 0, by at least |theta2|.
  const float psi_off = fabs(wrap_angle(psi0 - ctx.psi_cur_rad));
  if (!(cost <= fabs(cur.rad[1])) || psi_off + cost > kTrustRad) return false;
  if (fabs(m.c2) > 0.98f) return false;
  for (int i = 0; i < 3; ++i) {
    if (fabs(m.n[i] - first.n[i]) > 0.5f) return false;
  }
  out->status = IkStatus::Ok;
  out->q = q;
  out->type = classify(q);
  return true;
}

}  // namespace detail
}  // namespace kin
}  // namespace redarm
