// Bus driver core: link I/O, the transaction in flight (timeouts, retries), ACK dispatch,
// fault latching and the angle/count conversions.
#include "herkulex/hx_bus.h"

#include <string.h>

namespace redarm {
namespace herkulex {

namespace {
// Time comparisons that survive the 71-minute wrap of a 32-bit microsecond clock.
inline bool reached(uint32_t now_us, uint32_t t_us) { return (int32_t)(now_us - t_us) >= 0; }
}  // namespace

const char* error_name(HxError e) {
  switch (e) {
    case HxError::Ok: return "ok";
    case HxError::Busy: return "busy";
    case HxError::BadArgument: return "bad_argument";
    case HxError::OutOfRange: return "out_of_range";
    case HxError::NotReady: return "not_ready";
    case HxError::TorqueOff: return "torque_off";
    case HxError::Faulted: return "faulted";
    case HxError::NoReply: return "no_reply";
    case HxError::BadChecksum: return "bad_checksum";
    case HxError::BadReply: return "bad_reply";
    case HxError::TorqueRefused: return "torque_refused";
    case HxError::InputVoltage: return "voltage";
    case HxError::PotLimit: return "pot_limit";
    case HxError::OverTemperature: return "temperature";
    case HxError::Overload: return "overload";
    case HxError::DriverFault: return "driver_fault";
    case HxError::EepDistorted: return "eep_distorted";
  }
  return "unknown";
}

HxError fault_from_status(uint8_t e) {
  if (e & kErrOverload) return HxError::Overload;
  if (e & kErrDriverFault) return HxError::DriverFault;
  if (e & kErrTemperature) return HxError::OverTemperature;
  if (e & kErrInputVoltage) return HxError::InputVoltage;
  if (e & kErrPotLimit) return HxError::PotLimit;
  if (e & kErrEepDistorted) return HxError::EepDistorted;
  return HxError::Ok;
}

BusConfig default_bus_config() {
  BusConfig c;
  c.baud = 117647;
  c.reply_margin_us = 3000;
  c.max_retries = 2;
  c.init_torque = (uint8_t)Torque::Brake;
  c.gap_us = 200;
  return c;
}

Bus::Bus() : link_(nullptr), count_(0), byte_us_q8_(0), parser_(rx_buf_, sizeof(rx_buf_)) {
  memset(&cfg_, 0, sizeof(cfg_));
  memset(cal_, 0, sizeof(cal_));
  memset(servo_, 0, sizeof(servo_));
  memset(&stats_, 0, sizeof(stats_));
  tx_free_us_ = 0;
  waiting_ = false;
  unit_ = kUnitNone;
  wait_joint_ = wait_cmd_ = wait_addr_ = wait_len_ = failures_ = 0;
  memset(lo_f_, 0, sizeof(lo_f_));
  memset(hi_f_, 0, sizeof(hi_f_));
  memset(rad_scale_, 0, sizeof(rad_scale_));
  memset(lo_bits_, 0, sizeof(lo_bits_));
  memset(hi_bits_, 0, sizeof(hi_bits_));
  memset(count_offset_, 0, sizeof(count_offset_));
  memset(rad_lo_key_, 0, sizeof(rad_lo_key_));
  memset(rad_hi_key_, 0, sizeof(rad_hi_key_));
  rad_exact_ = 0;
  rad_exact_all_ = 0xFF;  // never equal to rad_exact_ before begin()
  saw_bad_checksum_ = saw_bad_reply_ = false;
  sent_us_ = timeout_us_ = 0;
  jog_pending_ = stop_pending_ = false;
  jog_ticks_ = 0;
  memset(jog_count_, 0, sizeof(jog_count_));
  op_ = kOpNone;
  op_joint_ = op_last_ = op_step_ = op_torque_ = op_addr_ = op_len_ = 0;
  op_mem_ = Memory::Ram;
  memset(reg_buf_, 0, sizeof(reg_buf_));
  result_ = HxError::Ok;
  ready_ = false;
  torque_ = (uint8_t)Torque::Free;
  poll_period_us_ = last_poll_us_ = 0;
  poll_joint_ = clear_pending_ = fault_reported_ = 0;
}

static bool cal_ok(const JointCal& c) {
  return c.id <= kMaxId && (c.direction == 1 || c.direction == -1) && c.min_count < c.max_count &&
         c.max_count <= kMaxCount && c.zero_deg == c.zero_deg && c.zero_deg > -170.0f &&
         c.zero_deg < 170.0f;
}

HxError Bus::begin(ByteLink* link, const JointCal* joints, uint8_t count, const BusConfig& cfg) {
  // 57600 is the slowest HerkuleX rate; below 39063 baud the byte time would not fit 16 bits.
  if (!link || !joints || count == 0 || count > kMaxServos || cfg.baud < 39063)
    return HxError::BadArgument;
  for (uint8_t i = 0; i < count; ++i) {
    if (!cal_ok(joints[i])) return HxError::BadArgument;
    for (uint8_t j = 0; j < i; ++j)
      if (joints[j].id == joints[i].id) return HxError::BadArgument;
  }
  *this = Bus();
  parser_ = Parser(rx_buf_, sizeof(rx_buf_));  // the copy pointed at the temporary's buffer
  link_ = link;
  cfg_ = cfg;
  const uint32_t q8 = (2560000000UL + cfg.baud - 1) / cfg.baud;  // 10 bits x 1e6 us x 256
  byte_us_q8_ = q8 > 0xFFFFu ? 0xFFFFu : (uint16_t)q8;  // saturates below 39 kbaud
  count_ = count;
  for (uint8_t i = 0; i < count; ++i) {
    cal_[i] = joints[i];
    servo_[i].min_count = joints[i].min_count;
    servo_[i].max_count = joints[i].max_count;
    servo_[i].count = kCenterCount;
    servo_[i].max_temperature_raw = kFactoryMaxTemperatureRaw;
    servo_[i].min_voltage_raw = kFactoryMinVoltageRaw;
    servo_[i].max_voltage_raw = kFactoryMaxVoltageRaw;
    refresh_map(i);
    refresh_bounds(i);
  }
  return HxError::Ok;
}

void Bus::set_calibration(uint8_t joint, const JointCal& cal) {
  if (joint >= count_ || !cal_ok(cal)) return;
  cal_[joint] = cal;
  servo_[joint].min_count = cal.min_count;
  servo_[joint].max_count = cal.max_count;
  refresh_map(joint);
  refresh_bounds(joint);
  ready_ = false;  // the range must be intersected with the servo's again
}

void Bus::refresh_map(uint8_t joint) {
  const JointCal& c = cal_[joint];
  const float kDegPerRad = 57.2957795f;
  rad_scale_[joint] = (float)c.direction * kDegPerRad * (1.0f / kDegPerCount);
  count_offset_[joint] = c.zero_deg * (1.0f / kDegPerCount) + ((float)kCenterCount + 0.5f);
}

void Bus::refresh_bounds(uint8_t joint) {
  lo_f_[joint] = (float)servo_[joint].min_count;
  hi_f_[joint] = (float)servo_[joint].max_count + 1.0f;
  memcpy(&lo_bits_[joint], &lo_f_[joint], sizeof(uint32_t));
  memcpy(&hi_bits_[joint], &hi_f_[joint], sizeof(uint32_t));
  refresh_rad_bounds(joint);
}

// Wire time of `bytes` at the configured baud, 10 bits each. The per-byte time is kept in
// 1/256 us so this costs a multiply, not a 32-bit division (~45 us on the AVR).
uint32_t Bus::wire_us(uint8_t bytes) const { return ((uint32_t)bytes * byte_us_q8_ + 255u) >> 8; }

// Write tx_[0..size) to the link; when reply_len > 0 a transaction of `unit` is now in flight.
void Bus::send(Unit unit, uint8_t joint, uint8_t reply_len, uint32_t now_us) {
  const uint8_t size = tx_[2];
  if (!reached(now_us, tx_free_us_)) now_us = tx_free_us_;  // queued behind earlier bytes
  link_->write(tx_, size);
  ++stats_.requests;
  tx_free_us_ = now_us + wire_us(size) + cfg_.gap_us;
  if (reply_len == 0) return;
  parser_.reset();
  waiting_ = true;
  unit_ = unit;
  wait_joint_ = joint;
  wait_cmd_ = tx_[4];
  wait_addr_ = tx_[7];
  wait_len_ = tx_[8];
  sent_us_ = now_us;
  timeout_us_ = wire_us(size) + wire_us(reply_len) + cfg_.reply_margin_us;
}

void Bus::update(uint32_t now_us) {
  if (!link_) return;
  drain_rx(now_us);
  // sent_us_ may lie ahead of now (the request queued behind earlier bytes): signed compare.
  if (waiting_ && (int32_t)(now_us - sent_us_) > (int32_t)timeout_us_) {
    ++stats_.timeouts;
    fail_attempt(now_us);
  }
  if (!waiting_ || stop_pending_ || jog_pending_) start_next(now_us);
}

void Bus::drain_rx(uint32_t now_us) {
  uint8_t b;
  uint8_t budget = 64;  // bound the work per loop pass
  while (budget-- && link_->read(&b)) {
    const ParseEvent ev = parser_.feed(b);
    if (ev == ParseEvent::Packet) {
      handle_packet(parser_.packet(), now_us);
    } else if (ev == ParseEvent::BadChecksum) {
      ++stats_.bad_checksums;
      if (waiting_) {
        saw_bad_checksum_ = true;
        fail_attempt(now_us);  // the frame is complete: no point waiting for the timeout
      }
    } else if (ev == ParseEvent::BadSize || ev == ParseEvent::Overflow) {
      ++stats_.bad_checksums;
      if (waiting_) saw_bad_checksum_ = true;
    }
  }
}

void Bus::handle_packet(const Packet& p, uint32_t now_us) {
  Ack a;
  if (decode_ack(p, &a) != AckError::Ok) {
    // The awaited servo answering the awaited command, malformed: retry now.
    if (waiting_ && p.id == cal_[wait_joint_].id && (uint8_t)(p.cmd & ~kAckFlag) == wait_cmd_) {
      saw_bad_reply_ = true;
      fail_attempt(now_us);
    }
    return;
  }
  if (!waiting_ || a.id != cal_[wait_joint_].id || (uint8_t)a.request != wait_cmd_) return;
  const bool read = a.request == Cmd::RamRead || a.request == Cmd::EepRead;
  if (read && (a.addr != wait_addr_ || a.len != wait_len_)) return;  // a late ACK of another read
  waiting_ = false;
  ++stats_.replies;
  ServoState& s = servo_[wait_joint_];
  s.updated_us = now_us;
  s.asked_us = sent_us_;
  s.seen = true;
  if (a.request == Cmd::RamRead && a.addr == ram::kTorqueControl && a.len >= 8) {
    s.torque = a.bytes[0];
    s.voltage_raw = a.bytes[2];
    s.temperature_raw = a.bytes[3];
    s.count = (uint16_t)(get_le16(a.bytes + 6) & 0x3FF);  // bits 10..15 carry junk (§4.4)
  }
  handle_status(wait_joint_, a.status_error, a.status_detail);
  const Unit unit = unit_;
  unit_ = kUnitNone;
  failures_ = 0;
  saw_bad_checksum_ = saw_bad_reply_ = false;
  if (unit == kUnitOp) op_reply(a);
}

void Bus::handle_status(uint8_t joint, uint8_t err, uint8_t detail) {
  ServoState& s = servo_[joint];
  s.status_error = err;
  s.status_detail = detail;
  const HxError f = fault_from_status(err);
  if (f != HxError::Ok) latch(joint, f);
  if (err == kErrInvalidPacket) {  // one of our requests arrived corrupted: not a servo fault
    ++stats_.invalid_packet_flags;
    clear_pending_ |= (uint8_t)(1u << joint);
  }
  // Torque lost without an error (a servo reset by a brown-out): the arm is no longer held.
  if (op_ == kOpNone && ready_ && torque_ == (uint8_t)Torque::On && f == HxError::Ok &&
      !(detail & kDetMotorOn))
    latch(joint, HxError::TorqueRefused);
}

// What the servo measures now against its own limits: after a clear, a cause still present
// (the servo re-raises it only after ADC Fault Check Period, 504 ms: M999 would say ok and
// torque would come on for half a second).
HxError Bus::measured_condition(uint8_t joint) const {
  const ServoState& s = servo_[joint];
  if (s.temperature_raw > s.max_temperature_raw) return HxError::OverTemperature;
  if (s.voltage_raw < s.min_voltage_raw || s.voltage_raw > s.max_voltage_raw)
    return HxError::InputVoltage;
  return HxError::Ok;
}

void Bus::latch(uint8_t joint, HxError e) {
  if (servo_[joint].fault != HxError::Ok) return;  // keep the first cause
  servo_[joint].fault = e;
  fault_reported_ &= (uint8_t)~(1u << joint);
}

// A reply did not come (or came corrupted): retry the unit, or give up and latch.
void Bus::fail_attempt(uint32_t now_us) {
  waiting_ = false;
  const Unit unit = unit_;
  unit_ = kUnitNone;
  if (failures_ < cfg_.max_retries) {
    ++failures_;
    ++stats_.retries;
    if (unit == kUnitOp) op_step_ = 0;  // writes before the read may have been lost too
    else if (unit == kUnitPoll) poll_joint_ = wait_joint_;  // poll the same servo again
    last_poll_us_ = now_us - poll_period_us_;
    return;
  }
  const HxError e = saw_bad_checksum_ ? HxError::BadChecksum
                    : saw_bad_reply_   ? HxError::BadReply
                                       : HxError::NoReply;
  failures_ = 0;
  saw_bad_checksum_ = saw_bad_reply_ = false;
  latch(wait_joint_, e);
  if (unit == kUnitOp) op_next_joint(e);
}

bool Bus::faulted() const {
  for (uint8_t i = 0; i < count_; ++i)
    if (servo_[i].fault != HxError::Ok) return true;
  return false;
}

bool Bus::take_fault(Fault* out) {
  for (uint8_t i = 0; i < count_; ++i) {
    const uint8_t bit = (uint8_t)(1u << i);
    if (servo_[i].fault == HxError::Ok || (fault_reported_ & bit)) continue;
    fault_reported_ |= bit;
    out->joint = i;
    out->id = cal_[i].id;
    out->error = servo_[i].fault;
    out->status_error = servo_[i].status_error;
    out->status_detail = servo_[i].status_detail;
    return true;
  }
  return false;
}

// Hot path of every move (4 calls): no float division (~500 cycles on the AVR each), bounds
// precomputed as floats, one float -> integer conversion. NaN and huge angles fail the bounds.
bool Bus::joint_to_count(uint8_t joint, float joint_deg, uint16_t* count) const {
  if (joint >= count_) return false;
  const JointCal& c = cal_[joint];
  const float servo_deg = c.direction < 0 ? c.zero_deg - joint_deg : c.zero_deg + joint_deg;
  const float f = servo_deg * (1.0f / kDegPerCount) + ((float)kCenterCount + 0.5f);
  // f = exact count + 0.5: within half a count of the range counts as on it (clamped).
  if (!(f >= lo_f_[joint] && f <= hi_f_[joint])) return false;
  const uint16_t hi = servo_[joint].max_count;
  uint16_t n = (uint16_t)f;  // truncating f rounds the exact count
  *count = n > hi ? hi : n;
  return true;
}

float Bus::count_to_joint(uint8_t joint, uint16_t count) const {
  const JointCal& c = cal_[joint];
  const float servo_deg = ((float)count - (float)kCenterCount) * kDegPerCount;
  return (servo_deg - c.zero_deg) * (float)c.direction;
}

float Bus::position_deg(uint8_t joint) const {
  return joint < count_ ? count_to_joint(joint, servo_[joint].count) : 0.0f;
}

bool Bus::in_position(uint8_t joint) const {
  return joint < count_ && (servo_[joint].status_detail & kDetInposition) != 0;
}

bool Bus::all_in_position() const {
  for (uint8_t i = 0; i < count_; ++i)
    if (!in_position(i)) return false;
  return count_ > 0;
}

uint8_t Bus::ms_to_ticks(float ms) {
  // The compares on the bits (~60 cycles each as floats on the AVR, on every jog): for a
  // float > 0 (+inf included, NaN and -0 not) they lie in (0, +inf's], and t is then > 0.5.
  uint32_t b;
  memcpy(&b, &ms, sizeof(b));
  if (!(b != 0 && b <= 0x7F800000u)) return 0;
  const float t = ms * (1.0f / kTickMs) + 0.5f;
  const float top = (float)kMaxPlaytimeTicks;
  uint32_t tb, topb;
  memcpy(&tb, &t, sizeof(tb));
  memcpy(&topb, &top, sizeof(topb));
  return tb >= topb ? kMaxPlaytimeTicks : (uint8_t)t;
}

float Bus::min_duration_ms(float delta_deg) {
  const float d = delta_deg < 0 ? -delta_deg : delta_deg;
  return d / kMaxSpeedDegPerS * 1000.0f;
}

}  // namespace herkulex
}  // namespace redarm
