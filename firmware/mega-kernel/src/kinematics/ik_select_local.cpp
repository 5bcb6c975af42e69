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

}  // namespace

bool select_local(const SelectCtx& ctx, IkResult* out) {
  const ArmModel& arm = *ctx.arm;
  const Joints& cur = ctx.current;
  const Elbow e = cur.rad[1] < 0.0f ? Elbow::L : Elbow::R;
  const SolutionType t_r3 = e == Elbow::R ? SolutionType::RR : SolutionType::LR;
  const SolutionType t_l3 = e == Elbow::R ? SolutionType::RL : SolutionType::LL;
  const TypeMask mask = ctx.allowed & (type_bit(t_r3) | type_bit(t_l3));
  if (!mask) return false;

  float psi0 = ctx.psi_cur_rad;
  if (ctx.has_phi) {
    float lo, hi;
    psi_window(ctx, &lo, &hi);
    if (hi - lo < kTwoPi) psi0 = clamp_to_window(psi0, lo, hi);
  }
  const float l3 = arm.link_mm[2];
  const float c0 = cos(psi0), s0 = sin(psi0);
  const float p2x = ctx.wx_mm - l3 * c0, p2y = ctx.wy_mm - l3 * s0;
  TwoLink tl;
  if (!two_link(arm, p2x, p2y, e, &tl)) return false;
  // Self-motion tangent: sum of theta_i' = 1 and the wrist fixed, i.e.
  // a P2 + b (P2 - J2) = -l3 u(psi) for (theta1', theta2') = (a, b); det = l1 l2 sin theta2.
  const float ex = p2x - tl.j2x_mm, ey = p2y - tl.j2y_mm;
  const float det = p2x * ey - p2y * ex;
  if (!(fabs(det) > 1e-3f * arm.link_mm[0] * arm.link_mm[1])) return false;  // near stretched
  const float rx = -l3 * c0, ry = -l3 * s0;
  const float na = (rx * ey - ry * ex) / det, nb = (p2x * ry - p2y * rx) / det;
  const float n[4] = {na, nb, 1.0f - na - nb, ctx.has_phi ? -1.0f : 0.0f};
  const float q0[4] = {tl.t1_rad, tl.t2_rad, wrap_angle(psi0 - tl.t1_rad - tl.t2_rad),
                       ctx.has_phi ? wrap_angle(ctx.phi_rad - psi0) : cur.rad[3]};

  float lo = -kTrustRad, hi = kTrustRad;
  for (int i = 0; i < kJointCount; ++i) bound(q0[i], n[i], arm.min_rad[i], arm.max_rad[i], &lo, &hi);
  if (!(mask & type_bit(t_r3))) bound(q0[2], n[2], -kPi, -1e-6f, &lo, &hi);  // theta3 < 0 only
  if (!(mask & type_bit(t_l3))) bound(q0[2], n[2], 0.0f, kPi, &lo, &hi);     // theta3 >= 0 only
  if (!(lo <= hi)) return false;

  // The least of the convex piecewise linear cost: at an end or at a breakpoint.
  float d[4], cand[6];
  int nc = 0;
  cand[nc++] = lo;
  cand[nc++] = hi;
  for (int i = 0; i < kJointCount; ++i) {
    d[i] = q0[i] - cur.rad[i];
    if (n[i] > 1e-6f || n[i] < -1e-6f) {
      const float b = -d[i] / n[i];
      if (b > lo && b < hi) cand[nc++] = b;
    }
  }
  float delta = 0.0f, g_best = 1e30f;
  for (int k = 0; k < nc; ++k) {
    float g = 0.0f;
    for (int i = 0; i < kJointCount; ++i) g += fabs(d[i] + n[i] * cand[k]);
    if (g < g_best) g_best = g, delta = cand[k];
  }

  float c, s;
  small_sincos(delta, &c, &s);
  const float psi = wrap_angle(psi0 + delta);
  Joints q;
  const float cost = eval_at(ctx, psi, c0 * c - s0 * s, s0 * c + c0 * s, e, mask, &q);
  if (cost < 0.0f) return false;  // the linearisation stepped over a limit: search instead
  // Proof of nearness: any other solution has cost >= |its psi - current psi|, so only psi
  // within `cost` of the current one compete, and they lie where the model is trusted; one
  // of the other elbow moves theta2 across 0, by at least |theta2|.
  const float psi_off = fabs(wrap_angle(psi0 - ctx.psi_cur_rad));
  if (!(cost <= fabs(cur.rad[1])) || psi_off + cost > kTrustRad) return false;
  out->status = IkStatus::Ok;
  out->q = q;
  out->type = classify(q);
  return true;
}

}  // namespace detail
}  // namespace kin
}  // namespace redarm
