// HerkuleX bus glue: byte link over the board's bus UART, calibration, polling policy.
#include "app/servo_io.h"

#include "app/kernel.h"

#include "board/clock.h"
#include "board/serial.h"
#include "kinematics/kinematics.h"
#include "motion/planner.h"
#include "settings/settings.h"

namespace redarm {
namespace app {
namespace {

using herkulex::HxError;

class BoardLink : public herkulex::ByteLink {
 public:
  void write(const uint8_t* bytes, uint8_t n) override {
    board::serial_write(board::kPortBus, bytes, n);
  }
  bool read(uint8_t* b) override {
    int16_t c = board::serial_read(board::kPortBus);
    if (c < 0) return false;
    *b = (uint8_t)c;
    return true;
  }
};

class BusSink : public motion::JointSink {
 public:
  proto::Err move(const float joint_rad[4], float duration_ms) override {
    uint32_t t0 = board::micros_now();
    proto::Err e = hx_to_err(bus().move_rad(joint_rad, duration_ms, t0));
    Kernel& k = kernel();
    if (k.line_end_us) {
      // From the line's end to the bus driver, and the driver's own move() call.
      k.line_to_jog_us = t0 - k.line_end_us;
      k.jog_call_us = board::micros_now() - t0;
      k.line_end_us = 0;
    }
    return e;
  }
  void stop() override { bus().stop(board::micros_now()); }
};

BoardLink link;
BusSink sink;
herkulex::Bus the_bus;

// Polling: often while moving (faults stop motion quickly), slowly when idle, and not at all
// while a command line is arriving for an idle arm, so a G0's jog never waits behind a poll
// request; back to back while M400 waits for reads from after the motion's end.
constexpr uint32_t kPollMovingUs = 20000;
constexpr uint32_t kPollIdleUs = 100000;
constexpr uint32_t kPollFreshUs = 1;
// A poll request (9 bytes, 0.77 ms, then the 200 us gap) started this close to a due jog would
// delay it: the poll waits for the pass after the jog instead.
constexpr uint32_t kPollQuietUs = 1200;

uint16_t count_of(float servo_deg) {
  float c = servo_deg / herkulex::kDegPerCount + herkulex::kCenterCount;
  if (c < herkulex::kDefaultMinCount) c = herkulex::kDefaultMinCount;
  if (c > herkulex::kDefaultMaxCount) c = herkulex::kDefaultMaxCount;
  return (uint16_t)c;
}

}  // namespace

herkulex::Bus& bus() { return the_bus; }
motion::JointSink& joint_sink() { return sink; }

proto::Err hx_to_err(HxError e) {
  switch (e) {
    case HxError::Ok: return proto::Err::Ok;
    case HxError::OutOfRange: return proto::Err::joint_limits;
    case HxError::BadArgument: return proto::Err::bad_value;
    case HxError::TorqueOff: return proto::Err::motors_off;
    case HxError::Faulted: return proto::Err::fault;
    case HxError::Busy: return proto::Err::busy;
    // What the servo's status error says (a persisting over-temperature at M999's clear, an
    // error holding torque off at M17): a servo fault, not a bus one.
    case HxError::InputVoltage:
    case HxError::PotLimit:
    case HxError::OverTemperature:
    case HxError::Overload:
    case HxError::DriverFault:
    case HxError::EepDistorted: return proto::Err::fault;
    default: return proto::Err::servo_bus;
  }
}

void servo_begin(uint32_t now_us) {
  const settings::Settings& s = settings::current();
  const kin::ArmModel& arm = kin::default_arm();
  herkulex::JointCal cal[4];
  for (uint8_t j = 0; j < 4; ++j) {
    float a = s.direction[j] * motion::rad_to_deg(arm.min_rad[j]) + s.zero_deg[j];
    float b = s.direction[j] * motion::rad_to_deg(arm.max_rad[j]) + s.zero_deg[j];
    if (a > b) {
      float t = a;
      a = b;
      b = t;
    }
    // One count of slack each way for rounding; the kernel's own limit check comes first.
    uint16_t lo = count_of(a), hi = count_of(b);
    cal[j].id = s.servo_id[j];
    cal[j].direction = s.direction[j];
    cal[j].zero_deg = s.zero_deg[j];
    cal[j].min_count = lo > herkulex::kDefaultMinCount ? (uint16_t)(lo - 1) : lo;
    cal[j].max_count = hi < herkulex::kDefaultMaxCount ? (uint16_t)(hi + 1) : hi;
  }
  the_bus.begin(&link, cal, 4, herkulex::default_bus_config());
  the_bus.start_init(now_us);
}

void servo_update(uint32_t now_us, const PollNeeds& n) {
  uint32_t period;
  if (n.moving) {
    const bool jog_soon = n.jog_due_us && (int32_t)(n.jog_due_us - now_us) < (int32_t)kPollQuietUs;
    period = jog_soon ? 0 : kPollMovingUs;
  } else if (n.want_fresh) {
    period = kPollFreshUs;
  } else {
    period = n.input_pending ? 0 : kPollIdleUs;
  }
  the_bus.set_poll_period_us(period);
  the_bus.update(now_us);
}

bool servo_settled_since(uint32_t t_us) {
  if (!the_bus.ready()) return true;
  for (uint8_t j = 0; j < the_bus.count(); ++j) {
    const herkulex::ServoState& s = the_bus.servo(j);
    // Servos that stopped answering are not polled until cleared: nothing fresh will come.
    if (s.fault == HxError::NoReply || s.fault == HxError::BadChecksum) continue;
    if ((int32_t)(s.asked_us - t_us) < 0) return false;
    // The jog reached the servo a few ms after the executor started it: still arriving
    // unless it says it is in position (or holds no torque, or has a fault).
    const bool motor_on = (s.status_detail & herkulex::kDetMotorOn) != 0;
    if (motor_on && s.fault == HxError::Ok && !(s.status_detail & herkulex::kDetInposition))
      return false;
  }
  return true;
}

bool servo_measured(float joint_deg[4]) {
  if (!the_bus.ready()) return false;
  for (uint8_t j = 0; j < 4; ++j) {
    if (!the_bus.servo(j).seen) return false;
    joint_deg[j] = the_bus.position_deg(j);
  }
  return true;
}

}  // namespace app
}  // namespace redarm
