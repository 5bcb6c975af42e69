// The joint servos as the kernel sees them: the HerkuleX bus driver on Serial1, its
// calibration from settings, and the JointSink the executor sends targets to.
#pragma once

#include <stdint.h>

#include "herkulex/hx_bus.h"
#include "motion/executor.h"

namespace redarm {
namespace app {

void servo_begin(uint32_t now_us);  // calibration from settings, then the init sequence
// What decides the status polling of one pass.
struct PollNeeds {
  bool moving;         // the executor runs: poll often (faults stop motion quickly)
  bool input_pending;  // a line is arriving for an idle arm: no poll ahead of its jog
  bool want_fresh;     // M400 waits for reads made after the motion ended: back to back
  uint32_t jog_due_us; // when the executor sends its next jog (0 = none expected)
};
void servo_update(uint32_t now_us, const PollNeeds& needs);
// Every servo that answers has been read by a request sent at or after t_us and was then in
// position (or held no torque, or had a fault); true too when the bus is not initialised.
bool servo_settled_since(uint32_t t_us);
herkulex::Bus& bus();
motion::JointSink& joint_sink();
// Joint angles (deg) last measured by every servo, when all four have answered.
bool servo_measured(float joint_deg[4]);
proto::Err hx_to_err(herkulex::HxError e);

}  // namespace app
}  // namespace redarm
