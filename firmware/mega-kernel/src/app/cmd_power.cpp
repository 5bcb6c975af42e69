// Motors on/off, emergency stop and recovery: short state machines over the bus driver's
// sequences (each pass either starts a step, waits for it, or finishes).
#include <string.h>

#include "app/brake.h"
#include "app/commands.h"
#include "app/kernel.h"
#include "app/servo_io.h"
#include "board/clock.h"
#include "kinematics/kinematics.h"

namespace redarm {
namespace app {

using proto::Err;
using herkulex::HxError;

namespace {

constexpr uint32_t kStepTimeoutMs = 3000;

enum Step : uint32_t { kStart = 0, kInit, kClear, kTorque };

// scratch[0] = step, scratch[1] = when it began (ms).
Err wait_bus(Ctx& c, uint32_t next_step) {
  if (bus().busy()) {
    if (board::millis_now() - c.scratch[1] > kStepTimeoutMs) return Err::servo_bus;
    return kAgain;
  }
  if (bus().result() != HxError::Ok) return hx_to_err(bus().result());
  c.scratch[0] = next_step;
  c.scratch[1] = board::millis_now();
  return Err::Ok;
}

// Starts `s` now, or tells the caller to come back when the bus is free.
Err begin_step(Ctx& c, Step s, HxError started) {
  if (started == HxError::Busy) return kAgain;
  if (started != HxError::Ok) return hx_to_err(started);
  c.scratch[0] = s;
  c.scratch[1] = board::millis_now();
  return kAgain;
}

// The planned and executed pose follow what the servos measure (after torque-free moves by
// hand, after a stop), clamped into the limits.
void resync_pose() {
  float deg[4];
  if (!servo_measured(deg)) return;
  Kernel& k = kernel();
  const kin::ArmModel& arm = kin::default_arm();
  motion::PlanPose p = k.exec.now();
  for (uint8_t j = 0; j < 4; ++j) {
    float r = motion::deg_to_rad(deg[j]);
    if (r < arm.min_rad[j]) r = arm.min_rad[j];
    if (r > arm.max_rad[j]) r = arm.max_rad[j];
    p.q.rad[j] = r;
  }
  k.exec.reset(p);
  k.planner.reset(p);
}

// Torque to `t`: (re)initialise the bus first when it is not ready.
Err torque_machine(Ctx& c, herkulex::Torque t) {
  uint32_t now = board::micros_now();
  if (c.scratch[0] == kStart) {
    if (!bus().ready() && !bus().busy()) return begin_step(c, kInit, bus().start_init(now));
    if (bus().busy()) return kAgain;
    return begin_step(c, kTorque, bus().set_torque(t, now));
  }
  if (c.scratch[0] == kInit) {
    Err e = wait_bus(c, kStart);
    if (e != Err::Ok) return e;
    return begin_step(c, kTorque, bus().set_torque(t, now));
  }
  return wait_bus(c, kStart);
}

}  // namespace

Err cmd_M17(Ctx& c) {
  if (c.first_call) cancel_brake();
  Err e = torque_machine(c, herkulex::Torque::On);
  if (e != Err::Ok) return e;
  resync_pose();
  kernel().torque_on = true;
  return Err::Ok;
}

Err cmd_M18(Ctx& c) {
  if (c.first_call) cancel_brake();
  Err e = torque_machine(c, herkulex::Torque::Free);
  if (e != Err::Ok) return e;
  kernel().torque_on = false;
  return Err::Ok;
}

Err cmd_M112(Ctx& c) {
  Kernel& k = kernel();
  // Stopped already when its bytes came in: the line only answers (one @stop, one brake).
  if (k.m112_early[c.port] && k.stopped) {
    --k.m112_early[c.port];
    return Err::Ok;
  }
  stop_motion("M112", true);
  return Err::Ok;
}

Err cmd_M999(Ctx& c) {
  Kernel& k = kernel();
  uint32_t now = board::micros_now();
  if (c.first_call && !k.stopped && !k.faulted) return Err::Ok;
  if (c.first_call) cancel_brake();
  if (c.scratch[0] == kStart) {
    if (bus().busy()) return kAgain;
    if (!bus().ready()) return begin_step(c, kInit, bus().start_init(now));
    return begin_step(c, kClear, bus().clear(now));
  }
  if (c.scratch[0] == kInit || c.scratch[0] == kClear) {
    Err e = wait_bus(c, kTorque);
    if (e != Err::Ok) return e;
    herkulex::Torque t = k.torque_on ? herkulex::Torque::On : herkulex::Torque::Free;
    return begin_step(c, kTorque, bus().set_torque(t, now));
  }
  Err e = wait_bus(c, kStart);
  if (e != Err::Ok) return e;
  if (bus().faulted()) return Err::fault;
  k.stopped = false;
  k.faulted = false;
  k.m112_early[0] = k.m112_early[1] = 0;
  strcpy(k.fault_name, "none");
  resync_pose();
  return Err::Ok;
}

}  // namespace app
}  // namespace redarm
