// The default arm, from config/arm.json through the generated arm_defaults.h.
#include "kinematics/arm_defaults.h"
#include "kinematics/kinematics.h"

namespace redarm {
namespace kin {

namespace {
const ArmModel kDefaultArm = {REDARM_ARM_LINK_MM, REDARM_ARM_BASE_HEIGHT_MM, REDARM_ARM_MIN_RAD,
                              REDARM_ARM_MAX_RAD};
}  // namespace

const ArmModel& default_arm() { return kDefaultArm; }

}  // namespace kin
}  // namespace redarm
