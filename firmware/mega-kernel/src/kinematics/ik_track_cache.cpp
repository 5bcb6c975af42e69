// The tracking cache and its trig-free exact solve (see ik_track_cache.h).
#include "kinematics/ik_track_cache.h"

namespace redarm {
namespace kin {
namespace detail {

namespace {

TrackGeometry g_track = {{0, 0, 0}, {0, 0, 0}, 0, 0, 0, 0, 0, 0, 0, 0, false};

}  // namespace

const TrackGeometry* track_geometry(const ArmModel& arm, const Joints& cur) {
  TrackGeometry& g = g_track;
  if (g.valid && g.q[0] == cur.rad[0] && g.q[1] == cur.rad[1] && g.q[2] == cur.rad[2] &&
      g.l[0] == arm.link_mm[0] && g.l[1] == arm.link_mm[1] && g.l[2] == arm.link_mm[2])
    return &g;
  g.valid = false;
  if (!arm_valid(arm)) return nullptr;
  const float a1 = cur.rad[0], a2 = a1 + cur.rad[1], a3 = a2 + cur.rad[2];
  g.u1x = cos(a1), g.u1y = sin(a1);
  g.u2x = cos(a2), g.u2y = sin(a2);
  g.u3x = cos(a3), g.u3y = sin(a3);
  for (int i = 0; i < 3; ++i) g.q[i] = cur.rad[i], g.l[i] = arm.link_mm[i];
  const float l1 = arm.link_mm[0], l2 = arm.link_mm[1];
  g.l1sq_l2sq = l1 * l1 + l2 * l2;
  g.inv_2l1l2 = 0.5f / (l1 * l2);
  g.valid = true;
  return &g;
}

bool track_solve(const ArmModel& arm, const TrackGeometry& g, float wx, float wy, float ux,
                 float uy, float psi, Elbow e, TrackSolve* out) {
  const float l1 = arm.link_mm[0], l2 = arm.link_mm[1], l3 = arm.link_mm[2];
  const float px = wx - l3 * ux, py = wy - l3 * uy;
  const float r2 = px * px + py * py;
  float c2 = (r2 - g.l1sq_l2sq) * g.inv_2l1l2;
  if (!(c2 <= 1.0f && c2 >= -1.0f)) return false;  // the edges are left to the exact paths
  float s2 = sqrt(1.0f - c2 * c2);
  if (e == Elbow::L) s2 = -s2;
  // Link 1 along P2 turned back by the elbow angle: (cx, cy) / |P2|^2 (see two_link_dir).
  const float k1 = l1 + l2 * c2, k2 = l2 * s2;
  const float inv_r2 = 1.0f / r2;
  const float d1x = (px * k1 + py * k2) * inv_r2, d1y = (py * k1 - px * k2) * inv_r2;
  const float d2x = d1x * c2 - d1y * s2, d2y = d1y * c2 + d1x * s2;
  float turn1, turn12;
  if (!small_turn(g.u1x, g.u1y, d1x, d1y, &turn1) || !small_turn(g.u2x, g.u2y, d2x, d2y, &turn12))
    return false;
  out->q.rad[0] = wrap_once(g.q[0] + turn1);
  const float a12 = g.q[0] + g.q[1] + turn12;  // within two turns of 0: wrap_once twice
  out->q.rad[1] = wrap_once(wrap_once(a12 - out->q.rad[0]));
  out->q.rad[2] = wrap_once(wrap_once(psi - a12));
  out->q.rad[3] = 0.0f;
  out->d1x = d1x, out->d1y = d1y, out->d2x = d2x, out->d2y = d2y;
  out->c2 = c2;
  return true;
}

void track_store(const TrackSolve& s, float ux, float uy) {
  TrackGeometry& g = g_track;
  for (int i = 0; i < 3; ++i) g.q[i] = s.q.rad[i];
  g.u1x = s.d1x, g.u1y = s.d1y, g.u2x = s.d2x, g.u2y = s.d2y;
  g.u3x = ux, g.u3y = uy;
}

}  // namespace detail
}  // namespace kin
}  // namespace redarm
