// IK along a line: hold the orientation psi of link 3 from one point to the next and solve
// the two-link l1/l2 problem with the elbow of the held type. A handful of float operations
// (about a millisecond on the AVR), so a line gets new servo targets every 11.2 ms; when the
// held psi cannot reach the point within the limits, the caller falls back to the full
// selector (kin::solve_nearest) for that point.
#pragma once

#include "kinematics/kinematics.h"

namespace redarm {
namespace motion {

// Joints reaching (x, y) with link 3 at psi and theta2's sign from `type`; theta4 from phi
// when has_phi, else wrist_rule(phi). False when out of reach, out of limits or of another type.
bool line_ik(float x_mm, float y_mm, float psi_rad, bool has_phi, float phi_rad,
             kin::SolutionType type, kin::Joints* out);

// A line's step that moves a joint farther than this is a jump to another configuration (the
// servos, at 300 deg/s, cover 0.06 rad in a segment's 11.2 ms; the jumps seen are 0.7 to 1.6).
constexpr float kLineJumpRad = 0.25f;

// The next point of a line: held psi first (floats); where a limit or the edge of reach
// forbids it, psi slid just far enough (fixed point, kin::held_psi_run_fast on the one point);
// the nearest solution of the type otherwise. When that moves a joint more than max_step_rad
// (0: no bound), Discontinuous and *out untouched. Without may_search, where neither holds
// nor slides: Aborted (the selector's search state is in use by a planner's IK that this
// step runs inside), *out untouched.
kin::IkStatus line_step(float x_mm, float y_mm, bool has_phi, float phi_rad,
                        kin::SolutionType type, const kin::Joints& prev, kin::Joints* out,
                        float max_step_rad = 0.0f, bool may_search = true);

// line_step's last way on, the nearest of the type, with max_step_rad = kLineJumpRad: for the
// planner's check of a line, which holds and slides psi itself (kin::held_psi_run_fast).
kin::IkStatus line_step_nearest(float x_mm, float y_mm, bool has_phi, float phi_rad,
                                kin::SolutionType type, const kin::Joints& prev,
                                kin::Joints* out);

}  // namespace motion
}  // namespace redarm
