// Held-psi line IK: wrist point from psi, then the law of cosines for the l1/l2 pair.
#include "motion/line_ik.h"

#include <math.h>

#include "motion/planner.h"

namespace redarm {
namespace motion {

bool line_ik(float x_mm, float y_mm, float psi_rad, bool has_phi, float phi_rad,
             kin::SolutionType type, kin::Joints* out) {
  const kin::ArmModel& arm = kin::default_arm();
  const float l1 = arm.link_mm[0], l2 = arm.link_mm[1], l3 = arm.link_mm[2], l4 = arm.link_mm[3];
  // End of link 3 (l4 turns with phi), then joint 3's position.
  float px = x_mm - l4 * cosf(phi_rad), py = y_mm - l4 * sinf(phi_rad);
  float wx = px - l3 * cosf(psi_rad), wy = py - l3 * sinf(psi_rad);
  float c2 = (wx * wx + wy * wy - l1 * l1 - l2 * l2) / (2.0f * l1 * l2);
  if (!(c2 >= -1.0f && c2 <= 1.0f)) return false;
  bool elbow_r = type == kin::SolutionType::RR || type == kin::SolutionType::RL;
  float t2 = acosf(c2);
  if (!elbow_r) t2 = -t2;
  float t1 = atan2f(wy, wx) - atan2f(l2 * sinf(t2), l1 + l2 * cosf(t2));
  const float kPi = 3.14159265f;
  while (t1 > kPi) t1 -= 2 * kPi;
  while (t1 <= -kPi) t1 += 2 * kPi;
  float t3 = psi_rad - t1 - t2;
  while (t3 > kPi) t3 -= 2 * kPi;
  while (t3 <= -kPi) t3 += 2 * kPi;
  kin::Joints q = {{t1, t2, t3, 0.0f}};
  q.rad[3] = has_phi ? phi_rad - psi_rad : 0.0f;
  while (q.rad[3] > kPi) q.rad[3] -= 2 * kPi;
  while (q.rad[3] <= -kPi) q.rad[3] += 2 * kPi;
  if (!has_phi) q.rad[3] = wrist_for_phi(phi_rad, q);
  if (!kin::within_limits(arm, q) || kin::classify(q) != type) return false;
  *out = q;
  return true;
}

namespace {

// A step that moves a joint farther than max_step_rad (0: no bound): another configuration.
bool jumps(const kin::Joints& prev, const kin::Joints& q, float max_step_rad) {
  if (!(max_step_rad > 0.0f)) return false;
  for (int i = 0; i < 3; ++i) {
    if (fabsf(kin::wrap_angle(q.rad[i] - prev.rad[i])) > max_step_rad) return true;
  }
  return false;
}

// Held psi failed: the least joint motion from the last point of the same type, so psi slides
// just as much as it must (jumps of psi between segments would bow the path between them;
// the fixed-point selector keeps this within a segment's time on the AVR).
kin::IkStatus nearest_step(float x_mm, float y_mm, bool has_phi, float phi_rad,
                           kin::SolutionType type, const kin::Joints& prev, kin::Joints* out,
                           float max_step_rad) {
  kin::IkRequest req = {x_mm, y_mm, has_phi, phi_rad, kin::type_bit(type)};
  kin::IkResult r = kin::solve_nearest_fast(kin::default_arm(), req, prev);
  if (r.status != kin::IkStatus::Ok) return r.status;
  // Where the current configuration's set of psi ends, the nearest of the type is another
  // branch: a jump that would throw the tool off the line.
  if (jumps(prev, r.q, max_step_rad)) return kin::IkStatus::Discontinuous;
  *out = r.q;
  if (!has_phi) out->rad[3] = wrist_for_phi(phi_rad, r.q);
  return kin::IkStatus::Ok;
}

// Without phi the selector's (x, y) is the wrist: the tool less l4 along the orientation held
// (line_ik's own point).
void selector_point(float x_mm, float y_mm, bool has_phi, float phi_rad, float* wx, float* wy) {
  const float l4 = kin::default_arm().link_mm[3];
  *wx = x_mm;
  *wy = y_mm;
  if (!has_phi && l4 != 0.0f) {
    *wx -= l4 * cosf(phi_rad);
    *wy -= l4 * sinf(phi_rad);
  }
}

// Held psi failed: psi slid just enough for the joints to keep their limits, in fixed point
// (kin::held_psi_run_fast on the one point: about 3,000 cycles on the AVR, where the search
// is some 20,000, and it leaves the search's state alone, so it runs within a planner's IK).
// (wx, wy): the selector's point (selector_point).
bool slide_step(float wx, float wy, bool has_phi, float phi_rad, kin::SolutionType type,
                const kin::Joints& prev, kin::Joints* out, float max_step_rad) {
  const kin::LinePoints one = {wx, wy, wx, wy, has_phi, phi_rad, 0.0f, 1};
  uint16_t next;
  kin::Joints q;
  if (kin::held_psi_run_fast(kin::default_arm(), one, 1, prev, type, &next, &q) !=
      kin::IkStatus::Ok)
    return false;
  if (jumps(prev, q, max_step_rad)) return false;
  *out = q;
  if (!has_phi) out->rad[3] = wrist_for_phi(phi_rad, q);
  return true;
}

}  // namespace

kin::IkStatus line_step(float x_mm, float y_mm, bool has_phi, float phi_rad,
                        kin::SolutionType type, const kin::Joints& prev, kin::Joints* out,
                        float max_step_rad, bool may_search) {
  float psi = prev.rad[0] + prev.rad[1] + prev.rad[2];
  if (line_ik(x_mm, y_mm, psi, has_phi, phi_rad, type, out)) return kin::IkStatus::Ok;
  float wx, wy;
  selector_point(x_mm, y_mm, has_phi, phi_rad, &wx, &wy);
  if (slide_step(wx, wy, has_phi, phi_rad, type, prev, out, max_step_rad))
    return kin::IkStatus::Ok;
  if (!may_search) return kin::IkStatus::Aborted;
  return nearest_step(wx, wy, has_phi, phi_rad, type, prev, out, max_step_rad);
}

kin::IkStatus line_step_nearest(float x_mm, float y_mm, bool has_phi, float phi_rad,
                                kin::SolutionType type, const kin::Joints& prev,
                                kin::Joints* out) {
  float wx, wy;
  selector_point(x_mm, y_mm, has_phi, phi_rad, &wx, &wy);
  return nearest_step(wx, wy, has_phi, phi_rad, type, prev, out, kLineJumpRad);
}

}  // namespace motion
}  // namespace redarm
