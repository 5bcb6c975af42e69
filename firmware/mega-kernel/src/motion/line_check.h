// A G1's path checked before it is queued: point by point, as the executor will run it.
#pragma once

#include "kinematics/kinematics.h"
#include "protocol/command_table.h"

namespace redarm {
namespace motion {

// The points' spacing: under a segment's travel at 100 mm/s (1.1 mm), so a jump of the
// configuration between two of them shows as one (kLineJumpRad), as in the executor, and
// the arm's legal turns near a singular pose do not (0.16 rad per mm at worst, measured).
constexpr float kLinePathStepMm = 1.0f;
constexpr float kLinePathStepRad = 0.01f;  // phi's turn per point, for a line that turns it
constexpr uint16_t kLinePathPointsMax = 2000;

// Walks the line from start (joints q0, of `type`) to end: each point from the one before,
// psi held (in fixed point, kin::held_psi_run_fast), else the nearest of the type
// (line_step_nearest). Ok when every point is reached within the limits without a jump;
// else its error (unreachable, joint limits, wrong type, configuration jump) and the line
// must not start; Err::aborted when the IK's poll asks to stop (a `!`). The poll runs every
// few points, so a line that moves meanwhile gets its segments (the kernel sends them from
// there).
proto::Err check_line_path(const kin::Pose& start, const kin::Pose& end, bool has_phi,
                           kin::SolutionType type, const kin::Joints& q0);

}  // namespace motion
}  // namespace redarm
