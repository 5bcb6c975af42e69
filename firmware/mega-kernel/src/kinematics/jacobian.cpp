// Jacobian of (x, y, phi) and Yoshikawa's manipulability.
#include "kinematics/kin_internal.h"

namespace redarm {
namespace kin {

void jacobian(const ArmModel& arm, const Joints& q, float j[3][kJointCount]) {
  // Column i: d(x, y)/d theta_i is the tool's offset from joint i turned by 90 degrees;
  // d phi / d theta_i = 1 for every joint.
  float x[5], y[5];
  joint_points(arm, q, x, y);
  for (int i = 0; i < kJointCount; ++i) {
    j[0][i] = -(y[4] - y[i]);
    j[1][i] = x[4] - x[i];
    j[2][i] = 1.0f;
  }
}

namespace {
float det3(const float m[3][3]) {
  return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
         m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
         m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}
}  // namespace

float manipulability(const ArmModel& arm, const Joints& q) {
  // Square block: sqrt(det(J J^T)) = |det J|.
  float j[3][kJointCount];
  jacobian(arm, q, j);
  float m[3][3];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m[r][c] = j[r][c];
  return fabs(det3(m));
}

float manipulability_full(const ArmModel& arm, const Joints& q) {
  float j[3][kJointCount];
  jacobian(arm, q, j);
  float m[3][3];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      float sum = 0.0f;
      for (int k = 0; k < kJointCount; ++k) sum += j[r][k] * j[c][k];
      m[r][c] = sum;
    }
  const float d = det3(m);
  return d > 0.0f ? sqrt(d) : 0.0f;  // rounding can leave a singular J J^T slightly negative
}

}  // namespace kin
}  // namespace redarm
