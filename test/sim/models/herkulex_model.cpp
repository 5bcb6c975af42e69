// The servo bus: every servo hears every MCU byte; ACKs leave at the baud rate, and overlapping
// ACKs (a broadcast STAT) collide. Also the fault-injection spec parser for the harness.
#include "herkulex_model.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

namespace hxmodel {

BusModel::BusModel(const std::vector<uint8_t>& ids, double baud, const ServoOptions& opt)
    : baud_(baud) {
  for (uint8_t id : ids) servos_.emplace_back(new Servo(id, opt));
}

void BusModel::advance(double t_s) {
  for (auto& s : servos_) s->advance(t_s);
}

void BusModel::on_mcu_byte(uint8_t b, double t_s) {
  for (auto& s : servos_) {
    scratch_.clear();
    const double start = s->on_byte(b, t_s, &scratch_);
    if (start >= 0 && !scratch_.empty()) queue_reply(scratch_, start);
  }
}

void BusModel::queue_reply(const std::vector<uint8_t>& bytes, double start_s) {
  const double bt = byte_time_s();
  const bool collide = servos_.empty() ? true : servos_[0]->options().collide_replies;
  if (!collide && start_s < tx_free_s_) start_s = tx_free_s_;  // serialise instead
  for (size_t i = 0; i < bytes.size(); ++i) {
    const double t = start_s + (double)(i + 1) * bt;
    bool merged = false;
    if (collide && t < tx_free_s_ + bt / 2) {
      // Two drivers on one line: a 0 bit wins (wired-AND of the idle-high TTL line).
      for (TimedByte& o : out_)
        if (fabs(o.t_s - t) < bt / 2) {
          o.b &= bytes[i];
          merged = true;
          break;
        }
    }
    if (!merged) {
      auto it = out_.end();
      while (it != out_.begin() && (it - 1)->t_s > t) --it;
      out_.insert(it, TimedByte{t, bytes[i]});
    }
    if (t > tx_free_s_) tx_free_s_ = t;
  }
}

int BusModel::take_reply(double now_s, uint8_t* out, int max) {
  int n = 0;
  while (n < max && next_reply_byte(now_s, out + n)) ++n;
  return n;
}

bool BusModel::inject(int index, const char* what, double arg, double now_s, char* msg, int len) {
  if (index < 0 || index >= count()) {
    snprintf(msg, (size_t)len, "no servo at bus index %d", index);
    return false;
  }
  Servo& s = *servos_[(size_t)index];
  const std::string w = what;
  if (w == "silent") s.set_silent(arg != 0);
  else if (w == "disconnect") s.set_disconnected(arg != 0);
  else if (w == "corrupt") s.set_corrupt_rate(arg, (uint32_t)(index + 1));
  else if (w == "junk") s.set_position_junk((uint16_t)arg);
  else if (w == "badsize") s.set_bad_size_rate(arg);
  else if (w == "overload") s.schedule_condition(0x10, now_s, now_s);
  else if (w == "driver") s.schedule_condition(0x20, now_s, now_s);
  else if (w == "overheat" || w == "overtemp") s.schedule_condition(0x04, now_s, INFINITY);
  else if (w == "voltage") s.schedule_condition(0x01, now_s, INFINITY);
  else if (w == "push") s.schedule_push((float)arg, now_s, INFINITY);
  else if (w == "clear") s.end_faults(now_s);
  else {
    snprintf(msg, (size_t)len, "unknown fault '%s'", what);
    return false;
  }
  s.advance(now_s);
  snprintf(msg, (size_t)len, "servo %u %s %g", s.id(), what, arg);
  return true;
}

bool BusModel::next_reply_byte(double now_s, uint8_t* b) {
  if (out_.empty() || out_.front().t_s > now_s) return false;
  *b = out_.front().b;
  out_.pop_front();
  return true;
}

double BusModel::next_reply_time() const { return out_.empty() ? -1.0 : out_.front().t_s; }

Servo* BusModel::servo(int id) {
  for (auto& s : servos_)
    if (s->id() == id) return s.get();
  return nullptr;
}

float BusModel::position_deg(int id) {
  Servo* s = servo(id);
  return s ? s->position_deg() : NAN;
}

// Spec: KIND:ID[:ARG][@T_ON[-T_OFF]] with times in simulated seconds (default: now, forever).
bool BusModel::apply_fault(const std::string& spec, double now_s, std::string* err) {
  auto fail = [&](const char* why) {
    if (err) *err = std::string("bad servo fault '") + spec + "': " + why;
    return false;
  };
  std::string head = spec, when;
  const size_t at = spec.find('@');
  if (at != std::string::npos) {
    head = spec.substr(0, at);
    when = spec.substr(at + 1);
  }
  double t_on = now_s, t_off = INFINITY;
  if (!when.empty()) {
    char* end = nullptr;
    t_on = strtod(when.c_str(), &end);
    if (end == when.c_str()) return fail("time after @ is not a number");
    if (*end == '-') {
      const char* s2 = end + 1;
      t_off = strtod(s2, &end);
      if (end == s2 || t_off < t_on) return fail("end time is not a number after the start");
    }
    if (*end) return fail("junk after the time");
  }
  const size_t c1 = head.find(':');
  if (c1 == std::string::npos) return fail("expected KIND:ID");
  const std::string kind = head.substr(0, c1);
  std::string rest = head.substr(c1 + 1), arg;
  const size_t c2 = rest.find(':');
  if (c2 != std::string::npos) {
    arg = rest.substr(c2 + 1);
    rest = rest.substr(0, c2);
  }
  char* end = nullptr;
  const long id = strtol(rest.c_str(), &end, 0);
  if (end == rest.c_str() || *end) return fail("servo ID is not a number");
  Servo* s = servo((int)id);
  if (!s) return fail("no servo with that ID");
  const double num = arg.empty() ? NAN : strtod(arg.c_str(), &end);
  if (!arg.empty() && (end == arg.c_str() || *end)) return fail("argument is not a number");
  const bool one_shot = when.find('-') == std::string::npos;
  if (kind == "silent") {
    s->set_silent(arg.empty() || num != 0);
  } else if (kind == "disconnect") {
    s->set_disconnected(arg.empty() || num != 0);
  } else if (kind == "corrupt") {
    if (arg.empty() || num < 0 || num > 1) return fail("corrupt needs a rate in 0..1");
    s->set_corrupt_rate(num, (uint32_t)id);
  } else if (kind == "badsize") {
    if (arg.empty() || num < 0 || num > 1) return fail("badsize needs a rate in 0..1");
    s->set_bad_size_rate(num);
  } else if (kind == "junk") {
    s->set_position_junk(arg.empty() ? 0x6000 : (uint16_t)strtol(arg.c_str(), nullptr, 0));
  } else if (kind == "overload" || kind == "driver") {
    s->schedule_condition(kind == "overload" ? 0x10 : 0x20, t_on, one_shot ? t_on : t_off);
  } else if (kind == "clear") {
    s->end_faults(t_on);
  } else if (kind == "overtemp" || kind == "overheat" || kind == "voltage") {
    s->schedule_condition(kind == "voltage" ? 0x01 : 0x04, t_on, t_off);
  } else if (kind == "push") {
    if (arg.empty()) return fail("push needs an offset in degrees");
    s->schedule_push((float)num, t_on, t_off);
  } else {
    return fail("unknown kind (silent, disconnect, corrupt, junk, badsize, overload, driver, "
                "overtemp, voltage, push, clear)");
  }
  return true;
}

}  // namespace hxmodel
