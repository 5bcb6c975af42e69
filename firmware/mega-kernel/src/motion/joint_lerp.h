// Joints interpolated linearly (the executor's pieces, paced segments and pose estimates).
#pragma once

#include "kinematics/kinematics.h"

namespace redarm {
namespace motion {

inline void lerp_joints(const kin::Joints& a, const kin::Joints& b, float f, kin::Joints* out) {
  for (uint8_t j = 0; j < 4; ++j) out->rad[j] = a.rad[j] + (b.rad[j] - a.rad[j]) * f;
}

}  // namespace motion
}  // namespace redarm
