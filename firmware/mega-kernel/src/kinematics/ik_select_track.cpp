// The selector's fastest path, for a target next to the last one solved: no trigonometry.
//
// The kernel interpolates Cartesian moves in small steps and passes each result back as the
// current configuration. The unit vectors of links 1..3 of that result are kept here, so the
// next call linearises the arm at it without sin/cos: the self-motion tangent n and the
// keep-psi increment d (both from one 2 x 2 system), the least of sum |d_i + n_i dpsi| (a
// weighted median of the breakpoints), then one exact two-link solve at the chosen psi whose
// angles come as small increments from the kept directions (asin series, no atan2). The
// result is accepted only when it matches the linear model (so the model was right), keeps
// the limits and types, and passes the nearness proof of select_local; otherwise the slower
// paths run. Not reentrant (one cache): the kernel's motion loop is its only hot caller, and
// a mismatched cache only costs the sin/cos of rebuilding it.
#include "kinematics/ik_select.h"

namespace redarm {
namespace kin {
namespace detail {

namespace {

constexpr float kTrackTrustRad = 0.2f;  // largest step in psi taken from the model
constexpr float kModelTolRad = 3e-4f;  // largest disagreement of model and exact solution

struct Geometry {
  float q[3];                 // theta1..theta3 exactly as returned last time
  float l[3];                 // the links it was computed with
  float u1x, u1y, u2x, u2y;   // directions of links 1 and 2
  float u3x, u3y;             // direction of link 3: u(psi)
  bool valid;
};
Geometry g_cache = {{0, 0, 0}, {0, 0, 0}, 0, 0, 0, 0, 0, 0, false};

bool cache_matches(const ArmModel& arm, const Joints& cur) {
  return g_cache.valid && g_cache.q[0] == cur.rad[0] && g_cache.q[1] == cur.rad[1] &&
         g_cache.q[2] == cur.rad[2] && g_cache.l[0] == arm.link_mm[0] &&
         g_cache.l[1] == arm.link_mm[1] && g_cache.l[2] == arm.link_mm[2];
}

void rebuild_cache(const ArmModel& arm, const Joints& cur) {
  const float a1 = cur.rad[0], a2 = a1 + cur.rad[1], a3 = a2 + cur.rad[2];
  g_cache.u1x = cos(a1), g_cache.u1y = sin(a1);
  g_cache.u2x = cos(a2), g_cache.u2y = sin(a2);
  g_cache.u3x = cos(a3), g_cache.u3y = sin(a3);
  for (int i = 0; i < 3; ++i) g_cache.q[i] = cur.rad[i], g_cache.l[i] = arm.link_mm[i];
  g_cache.valid = true;
}

// asin(y) for |y| <= 0.2 to 2e-8: the angle between two unit vectors from their cross product.
float small_asin(float y) {
  const float y2 = y * y;
  return y * (1.0f + y2 * (1.0f / 6.0f + y2 * (3.0f / 40.0f + y2 * (5.0f / 112.0f))));
}

// The angle from unit vector a to unit vector b when it is small; false when it is not.
bool small_turn(float ax, float ay, float bx, float by, float* angle) {
  const float cr = ax * by - ay * bx, dot = ax * bx + ay * by;
  if (!(dot > 0.0f) || cr > 0.2f || cr < -0.2f) return false;
  *angle = small_asin(cr);
  return true;
}

}  // namespace

bool select_track(const SelectCtx& ctx, IkResult* out) {
  const ArmModel& arm = *ctx.arm;
  const Joints& cur = ctx.current;
  const Elbow e = cur.rad[1] < 0.0f ? Elbow::L : Elbow::R;
  const SolutionType t_r3 = e == Elbow::R ? SolutionType::RR : SolutionType::LR;
  const SolutionType t_l3 = e == Elbow::R ? SolutionType::RL : SolutionType::LL;
  const TypeMask mask = ctx.allowed & (type_bit(t_r3) | type_bit(t_l3));
  if (!mask) return false;
  if (!cache_matches(arm, cur)) rebuild_cache(arm, cur);
  const Geometry& g = g_cache;
  const float l1 = arm.link_mm[0], l2 = arm.link_mm[1], l3 = arm.link_mm[2];

  // Linearise at the current configuration: [P2, P2 - J2] (a, b) = rhs gives the tangent
  // (rhs = -l3 u3) and the keep-psi increment (rhs = (dWy, -dWx)); det = l1 l2 sin theta2.
  const float ex = l2 * g.u2x, ey = l2 * g.u2y;
  const float p2x = l1 * g.u1x + ex, p2y = l1 * g.u1y + ey;
  const float det = p2x * ey - p2y * ex;
  if (!(fabs(det) > 1e-3f * l1 * l2)) return false;
  const float inv_det = 1.0f / det;
  const float rx = -l3 * g.u3x, ry = -l3 * g.u3y;
  const float vx = ctx.wy_mm - (p2y - ry), vy = -(ctx.wx_mm - (p2x - rx));  // W_cur = P2 - r
  const float na = (rx * ey - ry * ex) * inv_det, nb = (p2x * ry - p2y * rx) * inv_det;
  const float da = (vx * ey - vy * ex) * inv_det, db = (p2x * vy - p2y * vx) * inv_det;
  float n[4] = {na, nb, 1.0f - na - nb, 0.0f};
  float d[4] = {da, db, -da - db, 0.0f};
  const float psi_c = ctx.psi_cur_rad;
  if (ctx.has_phi) {  // theta4 = phi - psi
    n[3] = -1.0f;
    d[3] = wrap_angle(ctx.phi_rad - psi_c) - cur.rad[3];
  }

  // Weighted median of the breakpoints -d_i / n_i (weights |n_i|): the least of the model.
  float b[4], w[4];
  int nb_count = 0;
  float w_total = 0.0f;
  for (int i = 0; i < kJointCount; ++i) {
    const float wi = fabs(n[i]);
    if (wi < 1e-6f) continue;
    float bi = -d[i] / n[i];
    int k = nb_count++;
    for (; k > 0 && b[k - 1] > bi; --k) b[k] = b[k - 1], w[k] = w[k - 1];
    b[k] = bi;
    w[k] = wi;
    w_total += wi;
  }
  float delta = 0.0f;
  float acc = 0.0f;
  for (int k = 0; k < nb_count; ++k) {
    acc += w[k];
    if (2.0f * acc >= w_total) {
      delta = b[k];
      break;
    }
  }
  if (!(delta <= kTrackTrustRad && delta >= -kTrackTrustRad)) return false;

  // The exact solve at psi_c + delta, angles as increments from the kept directions.
  const float x2 = delta * delta;
  const float cd = 1.0f - x2 * (0.5f - x2 * (1.0f / 24.0f - x2 * (1.0f / 720.0f)));
  const float sd = delta * (1.0f - x2 * (1.0f / 6.0f - x2 * (1.0f / 120.0f - x2 * (1.0f / 5040.0f))));
  const float ux = g.u3x * cd - g.u3y * sd, uy = g.u3y * cd + g.u3x * sd;
  const float px = ctx.wx_mm - l3 * ux, py = ctx.wy_mm - l3 * uy;
  float r2, c2, s2, cx, cy;
  if (!two_link_c2(l1, l2, px, py, &r2, &c2, &s2)) return false;
  if (e == Elbow::L) s2 = -s2;
  two_link_dir(l1, l2, px, py, c2, s2, &cx, &cy);
  const float inv_r2 = 1.0f / r2;
  const float d1x = cx * inv_r2, d1y = cy * inv_r2;
  const float d2x = d1x * c2 - d1y * s2, d2y = d1y * c2 + d1x * s2;  // link 1 turned by theta2
  float turn1, turn12;
  if (!small_turn(g.u1x, g.u1y, d1x, d1y, &turn1) || !small_turn(g.u2x, g.u2y, d2x, d2y, &turn12))
    return false;
  const float psi = wrap_angle(psi_c + delta);
  Joints q;
  q.rad[0] = wrap_angle(cur.rad[0] + turn1);
  const float a12 = cur.rad[0] + cur.rad[1] + turn12;
  q.rad[1] = wrap_angle(a12 - q.rad[0]);
  q.rad[2] = wrap_angle(psi - a12);
  q.rad[3] = ctx.has_phi ? wrap_angle(ctx.phi_rad - psi) : cur.rad[3];

  // Accept only what the model predicted, within the limits, of an allowed type, provably
  // nearest (see select_local: cost >= |dpsi|; the other elbow moves theta2 by >= |theta2|).
  for (int i = 0; i < 3; ++i) {
    const float err = q.rad[i] - (cur.rad[i] + d[i] + n[i] * delta);
    if (!(err <= kModelTolRad && err >= -kModelTolRad)) return false;
  }
  if (!within_limits(arm, q) || !(mask & type_bit(classify(q)))) return false;
  const float cost = joint_distance(q, cur);
  if (!(cost <= fabs(cur.rad[1])) || cost > kTrackTrustRad) return false;
  if (c2 > 0.98f || c2 < -0.98f) return false;  // near the reach edges theta2' is unbounded

  for (int i = 0; i < 3; ++i) g_cache.q[i] = q.rad[i];
  g_cache.u1x = d1x, g_cache.u1y = d1y;
  g_cache.u2x = d2x, g_cache.u2y = d2y;
  g_cache.u3x = ux, g_cache.u3y = uy;
  out->status = IkStatus::Ok;
  out->q = q;
  out->type = classify(q);
  return true;
}

}  // namespace detail
}  // namespace kin
}  // namespace redarm
