// Settings commands: calibration, servo IDs, speeds, FT90M pulses; save/load/reset/print.
#include "app/commands.h"
#include "board/pgm.h"
#include "app/kernel.h"
#include "app/servo_io.h"
#include "board/clock.h"
#include "settings/settings.h"

namespace redarm {
namespace app {

using proto::Err;

namespace {

const char kJoint[4] = {'A', 'B', 'C', 'D'};

// New calibration reaches the bus driver through a fresh init (torque is then off).
void reinit_servos() {
  servo_begin(board::micros_now());
  kernel().torque_on = false;
}

// Validates every given joint word with `ok`, then applies them all: nothing half-applied.
template <typename Ok, typename Apply>
Err per_joint(Ctx& c, Ok ok, Apply apply) {
  bool any = false;
  for (uint8_t j = 0; j < 4; ++j) {
    if (!c.w.has(kJoint[j])) continue;
    if (!ok(j, c.w.get(kJoint[j]))) return Err::bad_value;
    any = true;
  }
  for (uint8_t j = 0; j < 4; ++j) {
    if (c.w.has(kJoint[j])) apply(j, c.w.get(kJoint[j]));
  }
  return any ? Err::Ok : Err::missing_word;
}

void warn_defaults(settings::LoadResult r) {
  proto::Out(proto::kToBoth).pstr(RA_PSTR("@warn settings:defaults reason:")).str(settings::load_result_name(r)).end();
}

}  // namespace

Err cmd_M203(Ctx& c) {
  settings::Settings& s = settings::current();
  if (c.w.has('Z')) {
    float z = c.w.get('Z');
    if (!(z > 0 && z <= settings::kZSpeedMaxMmS)) return Err::bad_value;
  }
  // The limit is config/arm.json's rad/s in degrees (300 there is 299.99997 here): what M503
  // prints (one decimal) is taken back, up to half its last digit over, as the limit itself.
  Err e = per_joint(
      c, [](uint8_t j, float v) { return v > 0 && v <= settings::joint_speed_limit_deg_s(j) + 0.05f; },
      [&s](uint8_t j, float v) {
        const float limit = settings::joint_speed_limit_deg_s(j);
        s.max_speed_deg_s[j] = v < limit ? v : limit;
      });
  if (e == Err::missing_word && c.w.has('Z')) e = Err::Ok;
  if (e == Err::Ok && c.w.has('Z')) s.z_speed_mm_s = c.w.get('Z');
  return e;
}

Err cmd_M206(Ctx& c) {
  settings::Settings& s = settings::current();
  Err e = per_joint(
      c, [](uint8_t, float v) { return v >= -settings::kZeroMaxDeg && v <= settings::kZeroMaxDeg; },
      [&s](uint8_t j, float v) { s.zero_deg[j] = v; });
  if (e == Err::Ok) reinit_servos();
  return e;
}

Err cmd_M569(Ctx& c) {
  settings::Settings& s = settings::current();
  Err e = per_joint(c, [](uint8_t, float v) { return v == 1 || v == -1; },
                    [&s](uint8_t j, float v) { s.direction[j] = v > 0 ? 1 : -1; });
  if (e == Err::Ok) reinit_servos();
  return e;
}

Err cmd_M2510(Ctx& c) {
  settings::Settings& s = settings::current();
  // IDs must stay distinct after the change.
  uint8_t ids[4];
  for (uint8_t j = 0; j < 4; ++j) ids[j] = (uint8_t)c.w.get_or(kJoint[j], s.servo_id[j]);
  if (!settings::ids_distinct(ids)) return Err::bad_value;
  // Whole IDs: the words are int, which the dispatcher checks.
  Err e = per_joint(c, [](uint8_t, float v) { return v >= 1 && v <= 253; },
                    [&s](uint8_t j, float v) { s.servo_id[j] = (uint8_t)v; });
  if (e == Err::Ok) reinit_servos();
  return e;
}

Err cmd_M2520(Ctx& c) {
  settings::Settings& s = settings::current();
  if (!c.w.has('P')) return Err::missing_word;
  float p = c.w.get('P');
  if (p != 0 && p != 1) return Err::bad_value;
  uint16_t* lo = p == 0 ? &s.z_us_at_min : &s.grip_us_closed;
  uint16_t* hi = p == 0 ? &s.z_us_at_max : &s.grip_us_open;
  if (!c.w.has('L') && !c.w.has('H')) {  // a query: the calibration as it is
    c.out.pstr(RA_PSTR("P:")).u32((uint32_t)p).pstr(RA_PSTR(" L:")).u32(*lo).pstr(RA_PSTR(" H:")).u32(*hi).end();
    return Err::Ok;
  }
  float l = c.w.get_or('L', *lo), h = c.w.get_or('H', *hi);
  // Whole microseconds (int words: the dispatcher checks) and two distinct ends.
  if (!(l >= settings::kPulseMinUs && l <= settings::kPulseMaxUs && h >= settings::kPulseMinUs &&
        h <= settings::kPulseMaxUs) || !settings::pulses_distinct((uint16_t)l, (uint16_t)h)) {
    return Err::bad_value;
  }
  *lo = (uint16_t)l;
  *hi = (uint16_t)h;
  return Err::Ok;
}

Err cmd_M500(Ctx&) {
  // Check mode (M2303 S1) is a dry run, and the EEPROM outlives it: the ok, nothing written.
  if (kernel().check_mode) return Err::Ok;
  settings::save(&settings::current());
  settings::Settings check;
  return settings::load(&check) == settings::LoadResult::Ok ? Err::Ok : Err::storage;
}

Err cmd_M501(Ctx&) {
  settings::LoadResult r = settings::load(&settings::current());
  if (r != settings::LoadResult::Ok) warn_defaults(r);
  reinit_servos();
  return Err::Ok;
}

Err cmd_M502(Ctx&) {
  settings::defaults(&settings::current());
  reinit_servos();
  return Err::Ok;
}

Err cmd_M503(Ctx& c) {
  const settings::Settings& s = settings::current();
  proto::Out& o = c.out;
  o.pstr(RA_PSTR("M206"));
  for (uint8_t j = 0; j < 4; ++j) o.ch(' ').ch(kJoint[j]).fixed(s.zero_deg[j], 2);
  o.end().pstr(RA_PSTR("M569"));
  for (uint8_t j = 0; j < 4; ++j) o.ch(' ').ch(kJoint[j]).i32(s.direction[j]);
  o.end().pstr(RA_PSTR("M2510"));
  for (uint8_t j = 0; j < 4; ++j) o.ch(' ').ch(kJoint[j]).u32(s.servo_id[j]);
  o.end().pstr(RA_PSTR("M203"));
  for (uint8_t j = 0; j < 4; ++j) o.ch(' ').ch(kJoint[j]).fixed(s.max_speed_deg_s[j], 1);
  o.pstr(RA_PSTR(" Z")).fixed(s.z_speed_mm_s, 1).end();
  o.pstr(RA_PSTR("M2520 P0 L")).u32(s.z_us_at_min).pstr(RA_PSTR(" H")).u32(s.z_us_at_max).end();
  o.pstr(RA_PSTR("M2520 P1 L")).u32(s.grip_us_closed).pstr(RA_PSTR(" H")).u32(s.grip_us_open).end();
  return Err::Ok;
}

}  // namespace app
}  // namespace redarm
