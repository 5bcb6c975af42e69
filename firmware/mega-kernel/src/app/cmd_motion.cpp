// Motion commands: moves, dwell, home, coordinates mode, speed factor, type policy, check mode.
#include "app/commands.h"
#include "board/pgm.h"
#include "app/kernel.h"
#include "app/servo_io.h"
#include "board/clock.h"
#include "motion/ft90m.h"

namespace redarm {
namespace app {

using proto::Err;
using proto::Words;

namespace {

Err move(Ctx& c, bool linear) {
  Kernel& k = kernel();
  const Words& w = c.w;
  if (w.has('F') && !(w.get('F') > 0.0f && w.get('F') <= 1.0e6f)) return Err::bad_value;
  const motion::PlanPose& base = k.planner.pose();
  // FK costs about a millisecond on the AVR: only when a relative Cartesian word needs it.
  kin::Pose tool = {0, 0, 0, 0};
  if (k.relative && (w.has('X') || w.has('Y') || w.has('R'))) tool = k.planner.tool();
  // Not zeroed (~250 cycles on the AVR before a G0's jog): the planner reads a value only
  // when its `has` bit is set, and every field without one is set here.
  motion::MoveRequest m;
  m.linear = linear;
  m.has = 0;
  m.port = c.port;
  m.feed_per_min = w.get_or('F', k.feed_per_min);
  m.speed_factor = k.speed_factor;
  m.type_override = w.has('T') ? (uint8_t)w.get('T') : motion::kNoOverride;
  // Offsets only in relative mode: each float operation is ~5-10 us on the AVR, and this is
  // on the path from a G0's newline to its jog.
  const bool rel = k.relative;
  auto at = [&](char letter, float offset) {
    const float v = w.value[letter - 'A'];
    return rel ? v + offset : v;
  };
  if (w.has('X')) { m.has |= motion::kHasX; m.x_mm = at('X', tool.x_mm); }
  if (w.has('Y')) { m.has |= motion::kHasY; m.y_mm = at('Y', tool.y_mm); }
  if (w.has('R')) {
    m.has |= motion::kHasR;
    m.r_deg = at('R', rel ? motion::rad_to_deg(tool.phi_rad) : 0.0f);
  }
  if (w.has('Z')) { m.has |= motion::kHasZ; m.z_mm = at('Z', base.z_mm); }
  const uint8_t joints = (uint8_t)(w.present & 0x0F);  // A..D are bits 0..3
  m.has |= (uint16_t)((uint16_t)joints * motion::kHasA);
  for (uint8_t j = 0, bit = 1; j < 4; ++j, bit <<= 1) {
    if (!(joints & bit)) continue;
    m.joint_deg[j] = rel ? w.value[j] + motion::rad_to_deg(base.q.rad[j]) : w.value[j];
  }
  Err e = k.planner.plan_move(m, k.type_policy, speed_limits(), k.check_mode, &k.queue);
  if (e == Err::Ok && w.has('F')) k.feed_per_min = w.get('F');
  return e;
}

}  // namespace

Err cmd_G0(Ctx& c) { return move(c, false); }
Err cmd_G1(Ctx& c) { return move(c, true); }

Err cmd_G4(Ctx& c) {
  float ms = c.w.has('P') ? c.w.get('P') : c.w.get_or('S', 0.0f) * 1000.0f;
  if (c.w.has('P') && c.w.has('S')) return Err::bad_word;
  Kernel& k = kernel();
  return k.planner.plan_dwell(ms, c.port, k.check_mode, &k.queue);
}

Err cmd_G28(Ctx& c) {
  Kernel& k = kernel();
  motion::MoveRequest m = {};
  m.port = c.port;
  m.has = motion::kHasJoints | motion::kHasZ | motion::kHasGrip;
  m.z_mm = motion::z_home_mm();
  m.grip_pct = motion::grip_home_pct();
  m.speed_factor = k.speed_factor;
  m.type_override = motion::kNoOverride;
  return k.planner.plan_move(m, k.type_policy, speed_limits(), k.check_mode, &k.queue);
}

Err cmd_G90(Ctx&) {
  kernel().relative = false;
  return Err::Ok;
}

Err cmd_G91(Ctx&) {
  kernel().relative = true;
  return Err::Ok;
}

Err cmd_M220(Ctx& c) {
  if (!c.w.has('S')) {
    c.ok_begin();
    c.out.pstr(RA_PSTR(" S:")).fixed(kernel().speed_factor * 100.0f, 0);
    return Err::Ok;
  }
  float s = c.w.get('S');
  if (!(s >= 1.0f && s <= 100.0f)) return Err::bad_value;
  kernel().speed_factor = s / 100.0f;
  return Err::Ok;
}

Err servo_move(Ctx& c, uint8_t index, bool has_value, float value) {
  Kernel& k = kernel();
  if (index > 1) return Err::bad_value;
  if (!has_value) {
    const motion::PlanPose& p = k.planner.pose();
    c.out.pstr(RA_PSTR("P")).u32(index).pstr(RA_PSTR(" S")).fixed(index == 0 ? p.z_mm : p.grip_pct, 1).end();
    return Err::Ok;
  }
  if (!k.torque_on && !k.check_mode) return Err::motors_off;
  motion::MoveRequest m = {};
  m.port = c.port;
  m.speed_factor = k.speed_factor;
  m.type_override = motion::kNoOverride;
  if (index == 0) {
    m.has = motion::kHasZ;
    m.z_mm = value;
  } else {
    m.has = motion::kHasGrip;
    m.grip_pct = value;
  }
  return k.planner.plan_move(m, k.type_policy, speed_limits(), k.check_mode, &k.queue);
}

Err cmd_M280(Ctx& c) {
  if (!c.w.has('P')) return Err::missing_word;
  float p = c.w.get('P');
  if (p < 0 || p > 1) return Err::bad_value;
  return servo_move(c, (uint8_t)p, c.w.has('S'), c.w.get('S'));
}

Err cmd_M2232(Ctx& c) {
  if (!c.w.has('V')) return Err::missing_word;
  float v = c.w.get('V');
  if (v != 0 && v != 1) return Err::bad_value;
  return servo_move(c, 1, true, v == 1 ? 0.0f : 100.0f);
}

// Waits for the queue, then for status reads (requested after that) in which every servo is
// in position, so an M114 that follows reports where the servos ended (MA..MD), not where a
// poll during the motion saw them. scratch[0]: when the motion was seen done (board us, 0 =
// not yet).
constexpr uint32_t kFreshWaitMaxUs = 300000;  // a servo held off its goal: do not hang
// The servos' playtime is the move's duration rounded to 11.2 ms ticks: up to half a tick
// longer than the executor's.
constexpr uint32_t kSettleUs = 5600;

Err cmd_M400(Ctx& c) {
  Kernel& k = kernel();
  if (k.exec.active() || !k.queue.empty()) return kAgain;
  const uint32_t now = board::micros_now();
  if (!c.scratch[0]) c.scratch[0] = (now + kSettleUs) | 1u;  // 0 means "not yet"
  const uint32_t since = c.scratch[0];
  if (servo_settled_since(since) || (int32_t)(now - since) > (int32_t)kFreshWaitMaxUs) return Err::Ok;
  k.want_fresh = true;
  return kAgain;
}

Err cmd_M2300(Ctx& c) {
  Kernel& k = kernel();
  if (!c.w.has('T')) {
    c.ok_begin();
    c.out.pstr(RA_PSTR(" T:")).str(type_text(k.type_policy));
    return Err::Ok;
  }
  k.type_policy = (uint8_t)c.w.get('T');
  return Err::Ok;
}

Err cmd_M2303(Ctx& c) {
  Kernel& k = kernel();
  if (!c.w.has('S')) {
    c.ok_begin();
    c.out.pstr(RA_PSTR(" S:")).u32(k.check_mode ? 1 : 0);
    return Err::Ok;
  }
  float s = c.w.get('S');
  if (s != 0 && s != 1) return Err::bad_value;
  bool on = s == 1;
  if (on && !k.check_mode) {
    k.check_saved = k.planner.pose();
    k.check_saved_feed = k.feed_per_min;
  }
  if (!on && k.check_mode) {
    k.planner.reset(k.check_saved);
    k.feed_per_min = k.check_saved_feed;
  }
  k.check_mode = on;
  return Err::Ok;
}

const char* type_text(uint8_t t) {
  static const char* const kNames[] = {"RR", "RL", "LR", "LL", "ANY", "KEEP"};
  return t < 6 ? kNames[t] : "?";
}

}  // namespace app
}  // namespace redarm
