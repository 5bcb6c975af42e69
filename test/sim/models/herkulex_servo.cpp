// One DRS-0101 servo: framing, checksums, ACK policy, the register map and command execution.
#include <math.h>
#include <string.h>

#include "herkulex_model.h"

namespace hxmodel {
namespace {

constexpr uint8_t kRamSize = 74;
constexpr uint8_t kEepSize = 54;
constexpr uint8_t kEepMirror = 6;  // EEP addr = RAM addr + 6 for RAM 0..47

// Factory EEP image (reference §4.2, §4.3); byte 6 (ID) is filled per servo.
const uint8_t kFactoryEep[kEepSize] = {
    0x01, 0x01, 0x00, 0x90, 0x10, 0x00,              // model, version, baud, reserved
    0xFD, 0x01, 0x7F, 0x35, 0x00, 0xDE, 0x5B, 0x89,  // ID, ACK, alarm LED, torque pol, -, temp, V
    0x19, 0x2D, 0x00, 0x00, 0x00, 0x00,              // accel ratio, max accel, dead zone, sat
    0x00, 0x00, 0xFF, 0x03, 0xFE, 0x03,              // PWM offset, min PWM, max PWM, overload
    0x15, 0x00, 0xEA, 0x03,                          // min / max position
    0xB8, 0x01, 0x40, 0x1F, 0x00, 0x00,              // Kp, Kd, Ki
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // FF gains, reserved
    0x2D, 0x2D, 0x12, 0x1B, 0x96, 0x03, 0x03,        // periods, thresholds, margin
    0x00, 0x00, 0x00,                                // reserved, calibration difference
};

uint8_t xor_sum(const uint8_t* f, uint8_t size) {
  uint8_t x = (uint8_t)(f[2] ^ f[3] ^ f[4]);
  for (uint8_t i = 7; i < size; ++i) x ^= f[i];
  return x;
}

}  // namespace

Servo::Servo(uint8_t id, const ServoOptions& opt) : opt_(opt), rng_(1) {
  memcpy(eep_, kFactoryEep, sizeof(eep_));
  eep_[kEepMirror] = id;
  memset(ram_, 0, sizeof(ram_));
  load_ram_from_eep();
}

void Servo::load_ram_from_eep() {
  for (uint8_t a = 0; a < 48; ++a) ram_[a] = eep_[a + kEepMirror];
  for (uint8_t a = 48; a < kRamSize; ++a) ram_[a] = 0;  // status clear, torque free, LED off
  acting_policy_ = ram_[1];
  policy_stats_left_ = 0;
  turn_mode_ = false;
  pending_mode_ = 0;
  turn_vel_ = 0;
  has_goal_ = false;
  goal_ = from_ = pos_;
  t_total_ = 0;
}

void Servo::set_corrupt_rate(double p, uint32_t seed) {
  corrupt_p_ = p;
  rng_.seed(seed);
}

uint16_t Servo::calibrated_count() const {
  const int8_t cal = (int8_t)ram_[47];
  long c = lround(pos_ + push_now_) - cal;
  if (c < 0) c = 0;
  if (c > 1023) c = 1023;
  return (uint16_t)c;
}

float Servo::position_deg() const { return ((float)calibrated_count() - 512.0f) * 0.325f; }

void Servo::flag(uint8_t err, uint8_t detail) {
  ram_[48] |= err;
  ram_[49] |= (uint8_t)(detail & 0x3C);
}

uint8_t Servo::status_detail() const {
  uint8_t d = (uint8_t)(ram_[49] & 0x3C);
  if (moving()) d |= 0x01;
  if (in_position()) d |= 0x02;
  if (ram_[52] == 0x60) d |= 0x40;
  return d;
}

double Servo::on_byte(uint8_t b, double t_s, std::vector<uint8_t>* reply) {
  advance(t_s);
  if (t_s < last_t_) t_s = last_t_;  // time never runs backwards for a servo
  if (disconnected_ || t_s < deaf_until_) return -1;
  rx_last_t_ = t_s;
  switch (rx_len_) {
    case 0:
      if (b == 0xFF) rx_[rx_len_++] = b;
      return -1;
    case 1:
      if (b == 0xFF) rx_[rx_len_++] = b;
      else rx_len_ = 0;
      return -1;
    case 2:
      if (b == 0xFF) return -1;  // a run of FF is a longer header
      if (b < 7 || b > 223) {
        rx_len_ = 0;
        return -1;
      }
      break;
    default:
      break;
  }
  rx_[rx_len_++] = b;
  if (rx_len_ < 7 || rx_len_ < rx_[2]) return -1;
  rx_len_ = 0;
  const uint8_t size = rx_[2], pid = rx_[3];
  const bool mine = pid == ram_[0] || pid == 0xFE;
  const uint8_t x = xor_sum(rx_, size);
  const bool sum_ok = rx_[5] == (x & 0xFE) && rx_[6] == (uint8_t)(~x & 0xFE);
  if (!sum_ok) {
    if (mine || opt_.foreign_bad_checksum_flags) flag(0x08, 0x04);
    if (!mine || !opt_.reply_on_invalid || pid == 0xFE || acting_policy_ == 0) return -1;
    const size_t start = reply->size();
    finish_ack(reply, start);
    return reply->size() > start ? t_s + opt_.reply_latency_s : -1;
  }
  if (!mine) return -1;
  return execute(t_s, reply);
}

// Execute a checksum-valid frame addressed to us; append the ACK when the policy says so.
double Servo::execute(double t_s, std::vector<uint8_t>* reply) {
  const uint8_t size = rx_[2], pid = rx_[3], cmd = rx_[4];
  const uint8_t* d = rx_ + 7;
  const uint8_t n = (uint8_t)(size - 7);
  if (acting_policy_ != ram_[1] && policy_stats_left_ == 0) acting_policy_ = ram_[1];
  const uint8_t policy = acting_policy_;
  const bool is_read = cmd == 0x02 || cmd == 0x04;
  bool answer = cmd == 0x07 || (pid != 0xFE && (policy == 2 || (policy == 1 && is_read)));
  bool valid = true;
  const size_t start = reply->size();
  ++executed_;
  switch (cmd) {
    case 0x01:
    case 0x03:
      if (n < 3 || d[1] == 0 || n != 2 + d[1] || (cmd == 0x03 && d[0] + d[1] > 54) ||
          (cmd == 0x01 && (d[0] < 4 || d[0] + d[1] > kEepSize))) {
        valid = false;  // beyond the map, or read-only (RAM 54.., EEP 0..3)
        flag(0x08, 0x10);
      } else {
        exec_write(cmd == 0x01, d, n);
      }
      break;
    case 0x02:
    case 0x04:
      if (n != 2 || d[1] == 0 || d[0] + d[1] > (cmd == 0x02 ? kEepSize : kRamSize)) {
        valid = false;
        flag(0x08, 0x10);
      } else if (answer) {
        advance(t_s);
        exec_read(cmd == 0x02, d, n, reply);
        answer = false;  // the read ACK is already built
      }
      break;
    case 0x05:
    case 0x06:
      if ((cmd == 0x05 && (n == 0 || n % 5 != 0)) || (cmd == 0x06 && (n < 5 || (n - 1) % 4 != 0))) {
        valid = false;
        flag(0x08, 0x10);
      } else {
        exec_jog(cmd == 0x05, d, n, t_s);
      }
      break;
    case 0x07:
      if (n != 0) {
        valid = false;
        flag(0x08, 0x10);
      } else if (policy_stats_left_ > 0 && --policy_stats_left_ == 0) {
        acting_policy_ = ram_[1];
      }
      break;
    case 0x08:
      if (n != 2) {
        valid = false;
        flag(0x08, 0x10);
      } else {
        const uint8_t id = eep_[kEepMirror], baud = eep_[4];
        memcpy(eep_, kFactoryEep, sizeof(eep_));
        if (d[0]) eep_[kEepMirror] = id;
        if (d[1]) eep_[4] = baud;
      }
      break;
    case 0x09:
      deaf_until_ = t_s + opt_.boot_time_s;
      reboot_pending_ = true;
      break;
    default:
      valid = false;
      flag(0x08, 0x08);
      break;
  }
  if (!valid && !opt_.reply_on_invalid) answer = false;
  if (answer) {
    const uint8_t hdr[7] = {0xFF, 0xFF, 9, ram_[0], (uint8_t)(cmd | 0x40), 0, 0};
    reply->insert(reply->end(), hdr, hdr + 7);
    finish_ack(reply, start);
  }
  return reply->size() > start ? t_s + opt_.reply_latency_s : -1;
}

// Append the two status bytes (when the frame has none yet), fix size and checksums, and
// apply fault injection (silence, corruption, junk is applied at read time).
void Servo::finish_ack(std::vector<uint8_t>* reply, size_t start) {
  if (reply->size() == start) {  // an ACK to an invalid frame: echo its cmd
    const uint8_t hdr[7] = {0xFF, 0xFF, 9, ram_[0], (uint8_t)(rx_[4] | 0x40), 0, 0};
    reply->insert(reply->end(), hdr, hdr + 7);
  }
  reply->push_back(ram_[48]);
  reply->push_back(status_detail());
  uint8_t* f = reply->data() + start;
  const uint8_t size = (uint8_t)(reply->size() - start);
  f[2] = size;
  const uint8_t x = xor_sum(f, size);
  f[5] = (uint8_t)(x & 0xFE);
  f[6] = (uint8_t)(~x & 0xFE);
  if (silent_) {
    reply->resize(start);
    return;
  }
  if (bad_size_p_ > 0 && f[4] == 0x44 &&
      std::uniform_real_distribution<double>(0, 1)(rng_) < bad_size_p_)
    f[2] = (uint8_t)std::uniform_int_distribution<int>(0, 255)(rng_);
  if (corrupt_p_ > 0 && std::uniform_real_distribution<double>(0, 1)(rng_) < corrupt_p_) {
    const size_t i = start + std::uniform_int_distribution<size_t>(0, size - 1)(rng_);
    (*reply)[i] ^= (uint8_t)(1u << std::uniform_int_distribution<int>(0, 7)(rng_));
  }
}

bool Servo::exec_read(bool eep, const uint8_t* d, uint8_t n, std::vector<uint8_t>* reply) {
  const uint8_t addr = d[0], len = d[1];
  const uint8_t hdr[7] = {0xFF, 0xFF, 0, ram_[0], (uint8_t)(eep ? 0x42 : 0x44), 0, 0};
  const size_t start = reply->size();
  reply->insert(reply->end(), hdr, hdr + 7);
  reply->push_back(addr);
  reply->push_back(len);
  for (uint8_t i = 0; i < len; ++i) {
    const uint8_t a = (uint8_t)(addr + i);
    uint8_t v = eep ? eep_[a] : ram_[a];
    if (!eep && a == 49) v = status_detail();
    if (!eep && a == 59) v = (uint8_t)(v | (junk_ >> 8));
    reply->push_back(v);
  }
  finish_ack(reply, start);
  return true;
}

void Servo::exec_write(bool eep, const uint8_t* d, uint8_t n) {
  const uint8_t addr = d[0], len = d[1];
  for (uint8_t i = 0; i < len; ++i) {
    const uint8_t a = (uint8_t)(addr + i), v = d[2 + i];
    if (eep) {
      eep_[a] = v;  // takes effect at the next reboot (§4.1)
      continue;
    }
    switch (a) {
      case 1:
        ram_[1] = v;
        policy_stats_left_ = opt_.ack_policy_lag_stats;
        if (!policy_stats_left_) acting_policy_ = v;
        break;
      case 48:
        ram_[48] = (uint8_t)(v & 0x7F);
        break;
      case 49:
        ram_[49] = (uint8_t)(v & 0x3C);  // moving, inposition, motor-on are read-only
        break;
      case 52:
        write_torque(v);
        break;
      case 53:
        if (!(ram_[2] & ram_[48])) ram_[53] = (uint8_t)(v & 0x07);  // alarm LED owns it
        break;
      default:
        ram_[a] = v;
        break;
    }
  }
}

void Servo::write_torque(uint8_t v) {
  v &= 0x60;
  if (v == 0x20) v = 0x00;
  if (v == 0x60 && (ram_[3] & ram_[48])) return;  // torque policy: refused while the error is set
  if (v == 0x60 && ram_[52] != 0x60) {
    turn_mode_ = pending_mode_ != 0;
    ram_[56] = turn_mode_ ? 1 : 0;
    stop_here(last_t_);
  } else if (v != 0x60 && ram_[52] == 0x60) {
    stop_here(last_t_);
  }
  ram_[52] = v;
}

void Servo::exec_jog(bool individual, const uint8_t* d, uint8_t n, double t_s) {
  const uint8_t stride = individual ? 5 : 4;
  const uint8_t* tag = individual ? d : d + 1;
  const uint8_t count = (uint8_t)(individual ? n / 5 : (n - 1) / 4);
  for (uint8_t i = 0; i < count; ++i, tag += stride) {
    if (tag[3] != ram_[0]) continue;
    const uint16_t jog = (uint16_t)(tag[0] | (tag[1] << 8));
    const uint8_t set = tag[2];
    const uint8_t ticks = individual ? tag[4] : d[0];
    if (set & 0x20) continue;  // JOG invalid
    const uint8_t mode = (set & 0x02) ? 1 : 0;
    if (ram_[52] != 0x60) {
      pending_mode_ = mode;  // torque off: only the mode is taken (§3.2, M-p31)
      continue;
    }
    if (!(ram_[2] & ram_[48]))
      ram_[53] = (uint8_t)(((set >> 2) & 1) | (((set >> 3) & 1) << 1) | (((set >> 4) & 1) << 2));
    if ((mode != 0) != turn_mode_) continue;  // mode changes need torque off
    if ((set & 0x01) && opt_.stop_flag_holds) {
      stop_here(t_s);
      continue;
    }
    if (turn_mode_) {
      const double mag = (jog & 0x3FF) / 1023.0 * (60.0 / 0.166 / 0.325);
      turn_vel_ = (jog & 0x4000) ? -mag : mag;
      continue;
    }
    start_move((uint16_t)(jog & 0x7FFF), ticks, set, t_s);
  }
}

}  // namespace hxmodel
