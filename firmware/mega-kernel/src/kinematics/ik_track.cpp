// solve_track: hold psi (the tool's orientation) along interpolated moves; slide along a
// limit when holding it would cross one. All trig-free from the last result (ik_track_cache).
#include "kinematics/ik_track_cache.h"

namespace redarm {
namespace kin {

namespace {

constexpr float kInsideRad = 1e-4f;  // how far inside a limit a slide stops
constexpr float kMaxSlideRad = 0.2f;

struct Bounds {
  float lo[4], hi[4];
};

// Joint limits, with theta3's narrowed to the allowed sign when only one type of the elbow is.
bool bounds_for(const ArmModel& arm, TypeMask allowed, Elbow e, Bounds* b) {
  const TypeMask r3 = type_bit(e == Elbow::R ? SolutionType::RR : SolutionType::LR);
  const TypeMask l3 = type_bit(e == Elbow::R ? SolutionType::RL : SolutionType::LL);
  if (!(allowed & (r3 | l3))) return false;
  for (int i = 0; i < kJointCount; ++i) b->lo[i] = arm.min_rad[i], b->hi[i] = arm.max_rad[i];
  if (!(allowed & r3) && b->hi[2] > -kInsideRad) b->hi[2] = -kInsideRad;  // theta3 < 0 only
  if (!(allowed & l3) && b->lo[2] < 0.0f) b->lo[2] = 0.0f;                 // theta3 >= 0 only
  return b->lo[2] <= b->hi[2];
}

bool inside(const Bounds& b, const Joints& q) {
  for (int i = 0; i < kJointCount; ++i) {
    if (!(q.rad[i] >= b.lo[i] && q.rad[i] <= b.hi[i])) return false;
  }
  return true;
}

void rotate(float ux, float uy, float delta, float* rx, float* ry) {  // |delta| <= kMaxSlideRad
  const float x2 = delta * delta;
  const float cd = 1.0f - x2 * (0.5f - x2 * (1.0f / 24.0f - x2 * (1.0f / 720.0f)));
  const float sd = delta * (1.0f - x2 * (1.0f / 6.0f - x2 * (1.0f / 120.0f - x2 * (1.0f / 5040.0f))));
  *rx = ux * cd - uy * sd;
  *ry = uy * cd + ux * sd;
}

// Out of reach with psi held: the least turn of psi that brings |P2| back inside the annulus
// (1e-4 of its edge), by Newton on f = |P2|^2 - R^2, f' = -2 l3 cross(u, W). Trig-free.
bool reach_slide(const ArmModel& arm, float wx, float wy, float ux, float uy, float* delta) {
  const float l1 = arm.link_mm[0], l2 = arm.link_mm[1], l3 = arm.link_mm[2];
  const float px = wx - l3 * ux, py = wy - l3 * uy;
  const float r2 = px * px + py * py;
  const float outer = (l1 + l2) * (1.0f - 1e-4f), inner = fabs(l1 - l2) * (1.0f + 1e-4f);
  float goal2;
  if (r2 > outer * outer) goal2 = outer * outer;
  else if (r2 < inner * inner) goal2 = inner * inner;
  else return false;
  float d = 0.0f;
  for (int it = 0; it < 4; ++it) {
    float vx, vy;
    rotate(ux, uy, d, &vx, &vy);
    const float qx = wx - l3 * vx, qy = wy - l3 * vy;
    const float f = qx * qx + qy * qy - goal2;
    const float fp = -2.0f * l3 * (vx * wy - vy * wx);
    if (fabs(f) < 1e-4f * goal2) {
      *delta = d;
      return true;
    }
    if (!(fabs(fp) > 1e-6f * goal2)) return false;  // tangent to the edge: no turn helps
    d -= f / fp;
    if (!(fabs(d) <= kMaxSlideRad)) return false;
  }
  return false;
}

IkResult done(const detail::TrackSolve& ts, float ux, float uy) {
  detail::track_store(ts, ux, uy);
  IkResult out;
  out.status = IkStatus::Ok;
  out.q = ts.q;
  out.type = classify(ts.q);
  return out;
}

}  // namespace

IkResult solve_track(const ArmModel& arm, const IkRequest& req, const Joints& current) {
  IkResult out;
  detail::SelectCtx ctx;
  if (!detail::prepare(arm, req, current, &ctx, &out, false)) return out;
  const Joints& cur = ctx.current;
  const Elbow e = cur.rad[1] < 0.0f ? Elbow::L : Elbow::R;
  Bounds b;
  const detail::TrackGeometry* gp = detail::track_geometry(arm, cur);
  if (gp == nullptr || !bounds_for(arm, ctx.allowed, e, &b)) return solve_nearest(arm, req, current);
  const detail::TrackGeometry& g = *gp;
  const float psi = ctx.psi_cur_rad;
  detail::TrackSolve ts;
  if (!detail::track_solve(arm, g, ctx.wx_mm, ctx.wy_mm, g.u3x, g.u3y, psi, e, &ts)) {
    // Out of reach with psi held (a line towards the workspace's edge): turn psi to the edge.
    float d, ux, uy;
    if (!reach_slide(arm, ctx.wx_mm, ctx.wy_mm, g.u3x, g.u3y, &d))
      return solve_nearest(arm, req, current);
    rotate(g.u3x, g.u3y, d, &ux, &uy);
    const float psi2 = wrap_angle(psi + d);
    if (!detail::track_solve(arm, g, ctx.wx_mm, ctx.wy_mm, ux, uy, psi2, e, &ts))
      return solve_nearest(arm, req, current);
    ts.q.rad[3] = ctx.has_phi ? wrap_angle(ctx.phi_rad - psi2) : cur.rad[3];
    if (inside(b, ts.q)) return done(ts, ux, uy);
    return solve_nearest(arm, req, current);
  }
  ts.q.rad[3] = ctx.has_phi ? wrap_angle(ctx.phi_rad - psi) : cur.rad[3];
  if (inside(b, ts.q)) return done(ts, g.u3x, g.u3y);

  // Blocked: turn psi just far enough that the joint past its limit stops inside it, to first
  // order along the self-motion tangent at the held-psi solution (see ik_select_local).
  const float l1 = arm.link_mm[0], l2 = arm.link_mm[1], l3 = arm.link_mm[2];
  const float ex = l2 * ts.d2x, ey = l2 * ts.d2y;
  const float p2x = l1 * ts.d1x + ex, p2y = l1 * ts.d1y + ey;
  const float det = p2x * ey - p2y * ex;
  if (!(fabs(det) > 1e-3f * l1 * l2)) return solve_nearest(arm, req, current);
  const float rx = -l3 * g.u3x, ry = -l3 * g.u3y;
  const float na = (rx * ey - ry * ex) / det, nb = (p2x * ry - p2y * rx) / det;
  const float n[4] = {na, nb, 1.0f - na - nb, ctx.has_phi ? -1.0f : 0.0f};
  float delta = 0.0f, target = 0.0f;
  int k = -1;
  for (int i = 0; i < kJointCount; ++i) {
    const float v = ts.q.rad[i];
    float goal;
    if (v < b.lo[i]) goal = b.lo[i] + kInsideRad;
    else if (v > b.hi[i]) goal = b.hi[i] - kInsideRad;
    else continue;
    if (!(fabs(n[i]) > 1e-3f)) return solve_nearest(arm, req, current);
    const float d = (goal - v) / n[i];
    if (fabs(d) > fabs(delta)) delta = d, target = goal, k = i;
  }
  // Then secant steps on theta_k(psi) = target: the tangent alone overshoots where the arm
  // curves, and each step is one more trig-free solve.
  float v_prev = ts.q.rad[k], d_prev = 0.0f;
  for (int it = 0; it < 3; ++it) {
    if (!(fabs(delta) <= kMaxSlideRad)) break;
    float ux, uy;
    rotate(g.u3x, g.u3y, delta, &ux, &uy);
    const float psi2 = wrap_angle(psi + delta);
    if (!detail::track_solve(arm, g, ctx.wx_mm, ctx.wy_mm, ux, uy, psi2, e, &ts)) break;
    ts.q.rad[3] = ctx.has_phi ? wrap_angle(ctx.phi_rad - psi2) : cur.rad[3];
    const float v = ts.q.rad[k];
    if (inside(b, ts.q) && fabs(v - target) < 5e-4f) return done(ts, ux, uy);
    const float slope = (v - v_prev) / (delta - d_prev);
    if (!(fabs(slope) > 1e-3f)) break;
    v_prev = v, d_prev = delta;
    delta += (target - v) / slope;
  }
  return solve_nearest(arm, req, current);  // two limits at once, or strongly curved
}

}  // namespace kin
}  // namespace redarm
