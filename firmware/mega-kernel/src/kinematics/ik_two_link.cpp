// The two-link l1/l2 solve at one orientation of link 3: the building block of every IK here.
#include "kinematics/kin_internal.h"

namespace redarm {
namespace kin {
namespace detail {

bool two_link(const ArmModel& arm, float px_mm, float py_mm, Elbow elbow, TwoLink* out) {
  const float l1 = arm.link_mm[0], l2 = arm.link_mm[1];
  const float r2 = px_mm * px_mm + py_mm * py_mm;
  float c2 = (r2 - l1 * l1 - l2 * l2) / (2.0f * l1 * l2);
  // A few ulps of slack: a fully stretched or folded arm rounds to |c2| = 1 + 1e-7.
  if (!(c2 <= 1.000001f && c2 >= -1.000001f)) return false;  // NaN lands here too
  if (c2 > 1.0f) c2 = 1.0f;
  if (c2 < -1.0f) c2 = -1.0f;
  const float s2_abs = sqrt(1.0f - c2 * c2);
  const float s2 = elbow == Elbow::R ? s2_abs : -s2_abs;
  // theta1 = atan2(P2) - atan2(l2 s2, l1 + l2 c2), folded into one atan2 (one call fewer on
  // the AVR) and already within (-pi, pi].
  const float k1 = l1 + l2 * c2, k2 = l2 * s2;
  const float cy = py_mm * k1 - px_mm * k2, cx = px_mm * k1 + py_mm * k2;
  out->t1_rad = atan2(cy, cx);
  out->t2_rad = atan2(s2, c2);
  // |(k1, k2)| = |P2|, so (cx, cy) / r2 is the unit vector along link 1: no sin/cos needed.
  if (r2 > 0.0f) {
    out->j2x_mm = l1 * cx / r2;
    out->j2y_mm = l1 * cy / r2;
  } else {
    out->j2x_mm = l1;
    out->j2y_mm = 0.0f;
  }
  return true;
}

bool solve_at_dir(const ArmModel& arm, float x_mm, float y_mm, float psi_rad, float cos_psi,
                  float sin_psi, Elbow elbow, Joints* q) {
  const float l3 = arm.link_mm[2];
  TwoLink s;
  if (!two_link(arm, x_mm - l3 * cos_psi, y_mm - l3 * sin_psi, elbow, &s)) return false;
  q->rad[0] = s.t1_rad;
  q->rad[1] = s.t2_rad;
  q->rad[2] = wrap_angle(psi_rad - s.t1_rad - s.t2_rad);
  q->rad[3] = 0.0f;
  return true;
}

}  // namespace detail

bool solve_at_psi(const ArmModel& arm, float x_mm, float y_mm, float psi_rad, Elbow elbow,
                  Joints* q) {
  if (q == nullptr || !detail::finite_f(x_mm) || !detail::finite_f(y_mm) ||
      !detail::finite_f(psi_rad))
    return false;
  return detail::solve_at_dir(arm, x_mm, y_mm, psi_rad, cos(psi_rad), sin(psi_rad), elbow, q);
}

}  // namespace kin
}  // namespace redarm
