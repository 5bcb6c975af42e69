// One DRS-0101 servo over time: trapezoid moves within the maximum speed, pushes, conditions,
// torque policy, garbage timeout and reboot.
#include <math.h>

#include "herkulex_model.h"

namespace hxmodel {
namespace {
constexpr double kTick_s = 0.0112;
constexpr double kMaxSpeedCountsPerS = 60.0 / 0.166 / 0.325;  // 0.166 s / 60 deg
}  // namespace

void Servo::start_move(uint16_t goal, uint8_t ticks, uint8_t set, double t_s) {
  const uint16_t lo = (uint16_t)(ram_[20] | (ram_[21] << 8));
  const uint16_t hi = (uint16_t)(ram_[22] | (ram_[23] << 8));
  if (goal < lo || goal > hi) {
    if (opt_.out_of_range != OutOfRangeGoal::Clamp) raise(0x02, t_s);
    if (opt_.out_of_range == OutOfRangeGoal::Ignore) return;
    goal = goal < lo ? lo : hi;
  }
  advance(t_s);
  from_ = pos_;
  goal_ = goal + (int8_t)ram_[47];  // absolute goal = calibrated + CalDiff
  t0_ = t_s;
  const double dist = fabs(goal_ - from_);
  double total = ticks * kTick_s;
  double acc = 0;
  if (opt_.acceleration_profile) {
    acc = total * ram_[8] / 100.0;
    if (acc > ram_[9] * kTick_s) acc = ram_[9] * kTick_s;
  }
  // The servo cannot beat its maximum speed: stretch the move (the peak is dist / (T - acc)).
  if (dist > 0 && (total - acc <= 0 || dist / (total - acc) > kMaxSpeedCountsPerS))
    total = dist / kMaxSpeedCountsPerS + acc;
  if (dist == 0) total = 0;
  t_acc_ = acc;
  t_total_ = total;
  has_goal_ = true;
  ram_[68] = (uint8_t)((long)goal_ & 0xFF);
  ram_[69] = (uint8_t)((long)goal_ >> 8);
}

void Servo::stop_here(double t_s) {
  from_ = goal_ = pos_;
  t0_ = t_s;
  t_total_ = 0;
  turn_vel_ = 0;
}

// Trajectory position (absolute counts) at t_s and its velocity.
double Servo::traj_at(double t_s, double* vel) const {
  *vel = 0;
  const double s = t_s - t0_;
  if (t_total_ <= 0 || s >= t_total_) return goal_;
  if (s <= 0) return from_;
  const double dist = goal_ - from_;
  const double ta = t_acc_, T = t_total_;
  const double v = dist / (T - ta);
  double d;
  if (ta <= 0) {
    d = v * s;
    *vel = v;
  } else if (s < ta) {
    d = 0.5 * v / ta * s * s;
    *vel = v * s / ta;
  } else if (s < T - ta) {
    d = 0.5 * v * ta + v * (s - ta);
    *vel = v;
  } else {
    const double r = T - s;
    d = dist - 0.5 * v / ta * r * r;
    *vel = v * r / ta;
  }
  return from_ + d;
}

bool Servo::moving() const {
  if (turn_mode_ && turn_vel_ != 0 && ram_[52] == 0x60) return true;
  return t_total_ > 0 && last_t_ < t0_ + t_total_;
}

bool Servo::in_position() const {
  if (ram_[52] != 0x60 || !has_goal_ || turn_mode_ || moving()) return false;
  return fabs((double)lround(pos_ + push_now_) - goal_) < ram_[44];
}

void Servo::raise(uint8_t err_bits, double t_s) {
  ram_[48] |= err_bits;
  if (ram_[3] & err_bits) {  // torque policy: release torque (and stay released, §6 #7)
    if (ram_[52] == 0x60) stop_here(t_s);
    ram_[52] = 0x00;
  }
  if (ram_[2] & err_bits) ram_[53] = 0x04;  // alarm LED: red
}

void Servo::schedule_condition(uint8_t error_bits, double t_on, double t_off) {
  conditions_.push_back(Condition{error_bits, t_on, t_off, false, -1});
}

void Servo::schedule_push(float offset_deg, double t_on, double t_off) {
  pushes_.push_back(Push{offset_deg / 0.325f, t_on, t_off});
}

void Servo::end_faults(double t_s) {
  for (Condition& c : conditions_) {
    if (c.t_on > t_s) c.fired = true;  // a scheduled one is cancelled
    if (c.t_off > t_s) c.t_off = c.t_on > t_s ? c.t_on : t_s;
  }
  for (Push& p : pushes_)
    if (p.t_off > t_s) p.t_off = p.t_on > t_s ? p.t_on : t_s;
  silent_ = disconnected_ = false;
  corrupt_p_ = bad_size_p_ = 0;
  junk_ = 0;
}

void Servo::update_pushes(double t_s) {
  double want = 0;
  bool active = false;
  for (const Push& p : pushes_)
    if (t_s >= p.t_on && t_s < p.t_off) {
      want += p.offset_count;
      active = true;
    }
  const double dt = t_s - last_t_;
  if (active) {
    push_now_ = want;
  } else if (push_now_ != 0) {
    if (ram_[52] == 0x00) {  // torque free: back-drivable, the joint stays where it was pushed
      pos_ += push_now_;
      from_ = goal_ = pos_;
      push_now_ = 0;
    } else {  // held: spring back at the maximum speed
      const double step = kMaxSpeedCountsPerS * dt;
      push_now_ = fabs(push_now_) <= step ? 0 : push_now_ - (push_now_ > 0 ? step : -step);
    }
  }
  // Torque on against a force beyond the margin for the Overload Detection Period: overload.
  if (active && ram_[52] == 0x60 && fabs(want) >= ram_[44]) {
    if (overload_since_ < 0) overload_since_ = t_s;
    if (t_s - overload_since_ >= ram_[42] * kTick_s) {
      raise(0x10, t_s);
      overload_since_ = -1;
    }
  } else {
    overload_since_ = -1;
  }
}

void Servo::advance(double t_s) {
  if (t_s < last_t_) t_s = last_t_;
  if (reboot_pending_ && t_s >= deaf_until_) {
    reboot_pending_ = false;
    rx_len_ = 0;
    load_ram_from_eep();  // §6 #12: EEP -> RAM, torque free, RAM-only changes lost
  }
  // Garbage check: a partial frame older than the period is dropped (§6 #5).
  if (rx_len_ > 0 && t_s - rx_last_t_ > ram_[40] * kTick_s) {
    rx_len_ = 0;
    flag(0x08, 0x20);
  }
  for (Condition& c : conditions_) {
    if (t_s < c.t_on) continue;
    const bool present = t_s < c.t_off;
    if (!c.fired) {
      c.fired = true;
      raise(c.bits, c.t_on);
    } else if (present && opt_.persisting_conditions_reassert && (ram_[48] & c.bits) != c.bits) {
      if (c.cleared_at < 0) c.cleared_at = t_s;
      if (t_s - c.cleared_at >= ram_[39] * kTick_s) {
        raise(c.bits, t_s);
        c.cleared_at = -1;
      }
    }
  }
  uint8_t temp = opt_.temperature_raw, volt = opt_.voltage_raw;
  for (const Condition& c : conditions_) {
    if (t_s < c.t_on || t_s >= c.t_off) continue;
    if (c.bits & 0x04) temp = (uint8_t)(ram_[5] + 1);
    if (c.bits & 0x01) volt = (uint8_t)(ram_[7] + 5);
  }
  update_pushes(t_s);
  double vel = 0;
  if (turn_mode_ && ram_[52] == 0x60) {
    pos_ += turn_vel_ * (t_s - last_t_);
    pos_ = fmod(fmod(pos_, 1024.0) + 1024.0, 1024.0);
    vel = turn_vel_;
  } else if (t_total_ > 0) {
    pos_ = traj_at(t_s, &vel);
    if (t_s >= t0_ + t_total_) {
      pos_ = goal_;
      t_total_ = 0;
    }
  }
  last_t_ = t_s;
  // Live read-only registers.
  ram_[54] = volt;
  ram_[55] = temp;
  ram_[56] = turn_mode_ ? 1 : 0;
  ram_[57] = (uint8_t)((long)floor(t_s / kTick_s) & 0xFF);
  const uint16_t cal = calibrated_count();
  const long abs_pos = lround(pos_ + push_now_);
  ram_[58] = (uint8_t)(cal & 0xFF);
  ram_[59] = (uint8_t)(cal >> 8);
  ram_[60] = (uint8_t)(abs_pos & 0xFF);
  ram_[61] = (uint8_t)((abs_pos >> 8) & 0xFF);
  const int16_t diff = (int16_t)lround(vel * kTick_s);  // counts per 11.2 ms
  ram_[62] = (uint8_t)(diff & 0xFF);
  ram_[63] = (uint8_t)((uint16_t)diff >> 8);
  const int16_t pwm = (int16_t)(ram_[52] == 0x60 ? (vel > 0 ? 200 : vel < 0 ? -200 : 0) : 0);
  ram_[64] = (uint8_t)(pwm & 0xFF);
  ram_[65] = (uint8_t)((uint16_t)pwm >> 8);
  const long traj = lround(pos_);
  ram_[70] = (uint8_t)(traj & 0xFF);
  ram_[71] = (uint8_t)((traj >> 8) & 0xFF);
  const int16_t dv = (int16_t)lround(vel);
  ram_[72] = (uint8_t)(dv & 0xFF);
  ram_[73] = (uint8_t)((uint16_t)dv >> 8);
}

}  // namespace hxmodel
