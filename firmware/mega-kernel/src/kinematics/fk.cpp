// Forward kinematics by the DH chain of thesis eq. 2.2-2.4, and the joint positions.
#include "kinematics/kin_internal.h"

namespace redarm {
namespace kin {

Pose forward(const ArmModel& arm, const Joints& q) {
  float x[5], y[5];
  joint_points(arm, q, x, y);
  Pose p;
  p.x_mm = x[4];
  p.y_mm = y[4];
  p.z_mm = arm.base_height_mm;  // the Z stage adds its own travel on top (kernel's concern)
  p.phi_rad = q.rad[0] + q.rad[1] + q.rad[2] + q.rad[3];
  return p;
}

void joint_points(const ArmModel& arm, const Joints& q, float x_mm[5], float y_mm[5]) {
  // T_4^0 = T_1^0 T_2^1 T_3^2 T_4^3 with alpha = 0 reduces to sums along cumulative angles.
  float ax = 0.0f, ay = 0.0f, angle = 0.0f;
  x_mm[0] = 0.0f;
  y_mm[0] = 0.0f;
  for (int i = 0; i < kJointCount; ++i) {
    angle += q.rad[i];
    const float l = arm.link_mm[i];
    if (l != 0.0f) {  // l4 = 0 on the thesis arm: skip its sin/cos (costly on the AVR)
      ax += l * cos(angle);
      ay += l * sin(angle);
    }
    x_mm[i + 1] = ax;
    y_mm[i + 1] = ay;
  }
}

}  // namespace kin
}  // namespace redarm
