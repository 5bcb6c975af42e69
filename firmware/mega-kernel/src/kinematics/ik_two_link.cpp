// The two-link l1/l2 solve at one orientation of link 3: the building block of every IK here.
#include "kinematics/kin_internal.h"

namespace redarm {
namespace kin {
namespace detail {

bool two_link(const ArmModel& arm, float px_mm, float py_mm, Elbow elbow, TwoLink* out) {
  const float l1 = arm.link_mm[0], l2 = arm.link_mm[1];
  float r2, c2, s2, cx, cy;
  if (!two_link_c2(l1, l2, px_mm, py_mm, &r2, &c2, &s2)) return false;
  if (elbow == Elbow::L) s2 = -s2;
  two_link_dir(l1, l2, px_mm, py_mm, c2, s2, &cx, &cy);
  out->t1_rad = atan2(cy, cx);
  out->t2_rad = atan2(s2, c2);
  // (cx, cy) / r2 is the unit vector along link 1: no sin/cos needed.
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
