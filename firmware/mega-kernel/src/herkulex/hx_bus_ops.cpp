// Bus driver sequences: init, torque, clear, register access, the synchronised S_JOG, stop and
// round-robin polling; start_next() picks what goes on the wire when it is free.
#include <string.h>

#include "common/float_bits.h"
#include "herkulex/hx_bus.h"

namespace redarm {
namespace herkulex {

namespace {
inline bool reached(uint32_t now_us, uint32_t t_us) { return (int32_t)(now_us - t_us) >= 0; }
constexpr uint8_t kStatusLen = 8;                     // RAM 52..59: torque .. position
constexpr uint8_t kStatusAckLen = 11 + kStatusLen;    // 19 bytes
// RAM 5..23 in one read: max temperature, min / max voltage (5..7) .. min / max position (20..23).
constexpr uint8_t kLimitsAddr = ram::kMaxTemperature;
constexpr uint8_t kLimitsLen = ram::kMaxPosition + 2 - kLimitsAddr;  // 19
constexpr uint8_t kRangeAt = ram::kMinPosition - kLimitsAddr;        // 15
constexpr float kMaxDurationMs = kMaxPlaytimeTicks * kTickMs + kTickMs / 2;
}  // namespace

HxError Bus::start_op(Op op, uint32_t now_us) {
  if (!link_) return HxError::NotReady;
  if (op_ != kOpNone) return HxError::Busy;
  op_ = op;
  op_step_ = 0;
  failures_ = 0;
  saw_bad_checksum_ = saw_bad_reply_ = false;
  result_ = HxError::Ok;
  if (op == kOpInit || op == kOpTorque || op == kOpClear) {
    op_joint_ = 0;
    op_last_ = (uint8_t)(count_ - 1);
  }
  start_next(now_us);
  return HxError::Ok;
}

HxError Bus::start_init(uint32_t now_us) {
  if (op_ != kOpNone) return HxError::Busy;
  ready_ = false;
  torque_ = (uint8_t)Torque::Free;
  op_torque_ = cfg_.init_torque;
  for (uint8_t i = 0; i < count_; ++i) {
    servo_[i].min_count = cal_[i].min_count;
    servo_[i].max_count = cal_[i].max_count;
    servo_[i].seen = false;
    refresh_bounds(i);
  }
  forget_faults();  // afresh, as clear(): a boot-time no_reply is not forever
  return start_op(kOpInit, now_us);
}

HxError Bus::set_torque(Torque t, uint32_t now_us) {
  if (t == Torque::On) {
    if (!ready_) return HxError::NotReady;
    if (op_ != kOpNone) return HxError::Busy;
    if (faulted()) return HxError::Faulted;
  } else if (op_ != kOpNone) {
    // Letting go is always allowed (M18, a fault handler): it pre-empts a running sequence.
    if (waiting_ && unit_ == kUnitOp) {
      waiting_ = false;
      unit_ = kUnitNone;
    }
    op_ = kOpNone;
  }
  op_torque_ = (uint8_t)t;
  if (t != Torque::On) torque_ = (uint8_t)t;  // refuse moves from now on, not after the check
  return start_op(kOpTorque, now_us);
}

HxError Bus::clear(uint32_t now_us) {
  if (op_ != kOpNone) return HxError::Busy;
  forget_faults();
  return start_op(kOpClear, now_us);
}

void Bus::forget_faults() {
  for (uint8_t i = 0; i < count_; ++i) servo_[i].fault = HxError::Ok;
  fault_reported_ = 0;
  clear_pending_ = 0;
}

static bool range_ok(Memory m, uint8_t addr, uint8_t len) {
  const uint8_t size = m == Memory::Ram ? ram::kSize : eep::kSize;
  return len >= 1 && len <= 8 && addr < size && (uint16_t)addr + len <= size;
}

HxError Bus::read_register(uint8_t joint, Memory m, uint8_t addr, uint8_t len, uint32_t now_us) {
  if (joint >= count_ || !range_ok(m, addr, len)) return HxError::BadArgument;
  if (op_ != kOpNone) return HxError::Busy;
  op_joint_ = op_last_ = joint;
  op_mem_ = m;
  op_addr_ = addr;
  op_len_ = len;
  return start_op(kOpRead, now_us);
}

HxError Bus::write_register(uint8_t joint, Memory m, uint8_t addr, const uint8_t* bytes,
                            uint8_t len, uint32_t now_us) {
  if (joint >= count_ || !bytes || !range_ok(m, addr, len)) return HxError::BadArgument;
  if (op_ != kOpNone) return HxError::Busy;
  memcpy(reg_buf_, bytes, len);
  op_joint_ = op_last_ = joint;
  op_mem_ = m;
  op_addr_ = addr;
  op_len_ = len;
  return start_op(kOpWrite, now_us);
}

HxError Bus::move_check(float duration_ms) const {
  const int32_t d = float_order(duration_ms);
  if (!(d >= 0 && d <= float_order(kMaxDurationMs))) return HxError::BadArgument;
  if (!ready_) return HxError::NotReady;
  if (faulted()) return HxError::Faulted;
  if (op_ != kOpNone) return HxError::Busy;
  if (torque_ != (uint8_t)Torque::On) return HxError::TorqueOff;
  return HxError::Ok;
}

HxError Bus::move(const float* joint_deg, float duration_ms, uint32_t now_us) {
  if (!joint_deg) return HxError::BadArgument;
  const HxError e = move_check(duration_ms);
  if (e != HxError::Ok) return e;
  uint16_t counts[kMaxServos];
  for (uint8_t i = 0; i < count_; ++i) {
    if (!(joint_deg[i] == joint_deg[i])) return HxError::BadArgument;  // NaN
    if (!joint_to_count(i, joint_deg[i], &counts[i])) return HxError::OutOfRange;
  }
  queue_jog(counts, duration_ms, now_us);
  return HxError::Ok;
}

HxError Bus::stop(uint32_t now_us) {
  if (!link_ || count_ == 0) return HxError::NotReady;
  // Hold at the measured position; a servo never heard from is left out rather than sent a
  // guessed goal (a servo that ignored the stop flag would go there).
  bool any = false;
  for (uint8_t i = 0; i < count_; ++i) any = any || servo_[i].seen;
  if (!any) return HxError::NotReady;
  jog_pending_ = false;
  stop_pending_ = true;
  start_next(now_us);
  return HxError::Ok;
}

// What goes on the wire next, by priority: stop, jog, sequence step, flag clearing, poll.
void Bus::start_next(uint32_t now_us) {
  if (stop_pending_) {
    if (waiting_) {  // abandon the transaction; a sequence re-issues its step afterwards
      waiting_ = false;
      unit_ = kUnitNone;
    }
    send_jog(now_us);
    return;
  }
  if (!reached(now_us, tx_free_us_)) return;
  // The bus is full duplex (the servos' TX lines are not the MCU's): a jog goes out while a
  // status poll's reply is still on its way in, instead of waiting up to a reply time (or a
  // timeout). A jog cannot be pending during a sequence (move() refuses then).
  if (jog_pending_ && (!waiting_ || unit_ == kUnitPoll)) {
    send_jog(now_us);
    return;
  }
  if (waiting_) return;
  if (op_ != kOpNone && op_request(now_us)) return;
  if (clear_pending_) {
    for (uint8_t j = 0; j < count_; ++j) {
      const uint8_t bit = (uint8_t)(1u << j);
      if (!(clear_pending_ & bit)) continue;
      clear_pending_ &= (uint8_t)~bit;
      if (build_clear_status(tx_, sizeof(tx_), cal_[j].id).error == CodecError::Ok)
        send(kUnitNone, j, 0, now_us);
      return;
    }
  }
  if (poll_period_us_ && ready_ && reached(now_us, last_poll_us_ + poll_period_us_)) {
    // A servo that stopped answering is left alone until clear(): each try costs a timeout
    // (~5 ms) that the others' polls would wait behind.
    uint8_t j = poll_joint_ < count_ ? poll_joint_ : 0;
    uint8_t tries = count_;
    while (tries && (servo_[j].fault == HxError::NoReply ||
                     servo_[j].fault == HxError::BadChecksum)) {
      j = (uint8_t)((j + 1) % count_);
      --tries;
    }
    if (!tries) return;
    if (build_ram_read(tx_, sizeof(tx_), cal_[j].id, ram::kTorqueControl, kStatusLen).error !=
        CodecError::Ok)
      return;
    last_poll_us_ = now_us;
    poll_joint_ = (uint8_t)((j + 1) % count_);
    send(kUnitPoll, j, kStatusAckLen, now_us);
  }
}

// Issue the current step of the running sequence; false when it had nothing to send.
bool Bus::op_request(uint32_t now_us) {
  const uint8_t j = op_joint_, id = cal_[j].id;
  BuildResult r = {0, CodecError::BadArgument};
  uint8_t reply = 0;
  switch (op_) {
    case kOpInit:
      if (op_step_ == 0) r = build_ack_policy(tx_, sizeof(tx_), id, AckPolicy::ReadsOnly);
      else if (op_step_ == 1) r = build_clear_status(tx_, sizeof(tx_), id);
      else if (op_step_ == 2) r = build_torque(tx_, sizeof(tx_), id, (Torque)op_torque_);
      else if (op_step_ == 3)
        r = build_ram_read(tx_, sizeof(tx_), id, kLimitsAddr, kLimitsLen);
      else r = build_ram_read(tx_, sizeof(tx_), id, ram::kTorqueControl, kStatusLen);
      reply = op_step_ == 3 ? (uint8_t)(11 + kLimitsLen) : op_step_ == 4 ? kStatusAckLen : 0;
      break;
    case kOpTorque:
      if (op_step_ == 0) r = build_torque(tx_, sizeof(tx_), id, (Torque)op_torque_);
      else r = build_ram_read(tx_, sizeof(tx_), id, ram::kTorqueControl, kStatusLen);
      reply = op_step_ == 0 ? 0 : kStatusAckLen;
      break;
    case kOpClear:
      if (op_step_ == 0) r = build_clear_status(tx_, sizeof(tx_), id);
      else r = build_ram_read(tx_, sizeof(tx_), id, ram::kTorqueControl, kStatusLen);
      reply = op_step_ == 0 ? 0 : kStatusAckLen;
      break;
    case kOpRead:
      r = op_mem_ == Memory::Ram ? build_ram_read(tx_, sizeof(tx_), id, op_addr_, op_len_)
                                 : build_eep_read(tx_, sizeof(tx_), id, op_addr_, op_len_);
      reply = (uint8_t)(11 + op_len_);
      break;
    case kOpWrite:
      if (op_step_ == 0)
        r = op_mem_ == Memory::Ram
                ? build_ram_write(tx_, sizeof(tx_), id, op_addr_, reg_buf_, op_len_)
                : build_eep_write(tx_, sizeof(tx_), id, op_addr_, reg_buf_, op_len_);
      else r = build_stat(tx_, sizeof(tx_), id);
      reply = op_step_ == 0 ? 0 : 9;
      break;
    case kOpNone:
      return false;
  }
  if (r.error != CodecError::Ok) {
    op_next_joint(HxError::BadArgument);
    return false;
  }
  send(reply ? kUnitOp : kUnitNone, j, reply, now_us);
  if (!reply) ++op_step_;  // unacknowledged write: on to the next step when the wire is free
  return true;
}

// The ACK the running sequence waited for.
void Bus::op_reply(const Ack& a) {
  const uint8_t j = op_joint_;
  ServoState& s = servo_[j];
  if (op_ == kOpInit && op_step_ == 3) {
    if (a.len == kLimitsLen) {  // intersect the kernel's range with the servo's own
      s.max_temperature_raw = a.bytes[0];
      s.min_voltage_raw = a.bytes[ram::kMinVoltage - kLimitsAddr];
      s.max_voltage_raw = a.bytes[ram::kMaxVoltage - kLimitsAddr];
      const uint16_t lo = (uint16_t)(get_le16(a.bytes + kRangeAt) & 0x3FF);
      const uint16_t hi = (uint16_t)(get_le16(a.bytes + kRangeAt + 2) & 0x3FF);
      if (lo > s.min_count) s.min_count = lo;
      if (hi < s.max_count) s.max_count = hi;
      refresh_bounds(j);
      if (s.min_count >= s.max_count) {
        latch(j, HxError::OutOfRange);
        op_next_joint(HxError::OutOfRange);
        return;
      }
    }
    op_step_ = 4;
    return;
  }
  HxError f = fault_from_status(a.status_error);
  if (f == HxError::Ok && (op_ == kOpInit || op_ == kOpClear)) {
    f = measured_condition(j);  // status just cleared, the cause still there
    if (f != HxError::Ok) latch(j, f);
  }
  if ((op_ == kOpInit || op_ == kOpTorque) && s.torque != op_torque_) {
    if (f != HxError::Ok) {  // torque policy holds torque off while the error is set
      op_next_joint(f);
      return;
    }
    if (failures_ < cfg_.max_retries) {  // the write may have been lost: write it again
      ++failures_;
      ++stats_.retries;
      op_step_ = 0;
      return;
    }
    latch(j, HxError::TorqueRefused);
    op_next_joint(HxError::TorqueRefused);
    return;
  }
  if (op_ == kOpRead)
    memcpy(reg_buf_, a.bytes, a.len <= sizeof(reg_buf_) ? a.len : sizeof(reg_buf_));
  op_next_joint(op_ == kOpRead || op_ == kOpWrite ? HxError::Ok : f);
}

void Bus::op_next_joint(HxError e) {
  if (e != HxError::Ok && result_ == HxError::Ok) result_ = e;
  failures_ = 0;
  saw_bad_checksum_ = saw_bad_reply_ = false;
  op_step_ = 0;
  if (op_joint_ < op_last_) {
    ++op_joint_;
    return;
  }
  const Op done = op_;
  op_ = kOpNone;
  if (done == kOpInit) ready_ = result_ == HxError::Ok;
  if (done == kOpInit || done == kOpTorque || done == kOpClear) {
    // What the servos hold now: one torque value for all, or Free (refusing moves) when mixed.
    uint8_t t = servo_[0].torque;
    for (uint8_t i = 1; i < count_; ++i)
      if (servo_[i].torque != t) t = (uint8_t)Torque::Free;
    torque_ = result_ == HxError::Ok ? t : (uint8_t)Torque::Free;
  }
}

}  // namespace herkulex
}  // namespace redarm
