// IK along a line: each interpolated point continues from the previous solution with the
// orientation psi of link 3 held (kin::solve_track: about 16,000 cycles on the AVR, so a line
// gets new servo targets every 11.2 ms), sliding along a joint limit when one is reached,
// and the nearest solution of the line's type when that is not enough.
#pragma once

#include "kinematics/kinematics.h"

namespace redarm {
namespace motion {

// The next point of a line of solution type `type`, from `prev`. Without phi the tool keeps
// orientation phi_rad when theta4 allows it (else theta4 stops at its nearest limit).
kin::IkStatus line_step(float x_mm, float y_mm, bool has_phi, float phi_rad,
                        kin::SolutionType type, const kin::Joints& prev, kin::Joints* out);

}  // namespace motion
}  // namespace redarm
