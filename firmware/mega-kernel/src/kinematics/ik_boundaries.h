// Closed-form boundary candidates of the feasible psi intervals (internal to kinematics/).
#pragma once

#include "kinematics/kin_internal.h"

namespace redarm {
namespace kin {
namespace detail {

constexpr int kMaxBoundaries = 40;  // 2 ends + 8 radius + 6 theta1 + 16 theta3, with room

// Writes the psi (in [-pi, pi], unsorted, possibly repeated) where the feasibility or the type
// of a solution at the wrist target (tx, ty) can change; returns how many.
int psi_boundaries(const ArmModel& arm, float tx, float ty, float* psi, int capacity);

// Limits of theta1..theta3 only (theta4 is the selector's own business).
bool limits123(const ArmModel& arm, const Joints& q);

// feasible_psi without the theta4 = 0 condition, for the selector (inputs already checked).
IkStatus feasible_psi_123(const ArmModel& arm, float x_mm, float y_mm, PsiIntervals* out);

}  // namespace detail
}  // namespace kin
}  // namespace redarm
