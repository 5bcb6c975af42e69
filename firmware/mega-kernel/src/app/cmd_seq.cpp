// Stored sequences: record the pose (teach-in by hand with the motors off), list, play, clear.
#include "app/commands.h"
#include "board/pgm.h"
#include "app/kernel.h"
#include "app/servo_io.h"
#include "board/serial.h"
#include "settings/seq_clear.h"
#include "settings/sequences.h"

namespace redarm {
namespace app {

using proto::Err;

namespace {

Err sequence_word(const proto::Words& w, uint8_t* s) {
  if (!w.has('S')) return Err::missing_word;
  float v = w.get('S');
  if (v < 0 || v >= seq::kSequences) return Err::no_sequence;
  *s = (uint8_t)v;
  return Err::Ok;
}

// The tool pose of the linear point at the cursor (scratch[3] says so), worked out on a pass
// of its own with the FK of the line's start (the planner keeps it): the line's checks then
// fit between two jogs (~8 ms), where the whole point (~10 ms) held the next jog up.
kin::Pose point_tool[board::kCommandPorts];

constexpr uint16_t kPointLineMax = 96;  // "pt 494 A:-180.00 ... Z:1234.5 G:100 move:G1\n" is 75

void print_point(proto::Out& o, uint16_t i, const seq::Point& p) {
  o.pstr(RA_PSTR("pt ")).u32(i);
  const char kNames[4] = {'A', 'B', 'C', 'D'};
  for (uint8_t j = 0; j < 4; ++j) o.ch(' ').ch(kNames[j]).ch(':').fixed(motion::rad_to_deg(p.joint_rad[j]), 2);
  o.pstr(RA_PSTR(" Z:")).fixed(p.z_mm, 1).pstr(RA_PSTR(" G:")).fixed(p.grip_pct, 0).str(p.linear ? " move:G1" : " move:G0").end();
}

}  // namespace

// Check mode (M2303 S1) is a dry run: the pose is the planned one (where the checked moves
// would have left the arm), everything is validated and the reply is the one a real append
// would give, but the EEPROM is not written.
Err cmd_M2410(Ctx& c) {
  if (seq::clearing()) return kAgain;  // the log is being compacted (M2413 on a port)
  uint8_t s;
  Err e = sequence_word(c.w, &s);
  if (e != Err::Ok) return e;
  const float linear = c.w.get_or('L', 0);
  if (linear != 0 && linear != 1) return Err::bad_value;
  Kernel& k = kernel();
  seq::Point p;
  const motion::PlanPose& now = k.check_mode ? k.planner.pose() : k.exec.now();
  float deg[4];
  for (uint8_t j = 0; j < 4; ++j) p.joint_rad[j] = now.q.rad[j];
  if (!k.torque_on && !k.check_mode) {
    if (!servo_measured(deg)) return Err::servo_bus;
    for (uint8_t j = 0; j < 4; ++j) p.joint_rad[j] = motion::deg_to_rad(deg[j]);
  }
  kin::Joints q;
  for (uint8_t j = 0; j < 4; ++j) q.rad[j] = p.joint_rad[j];
  if (!kin::within_limits(kin::default_arm(), q)) return Err::joint_limits;
  p.z_mm = now.z_mm;
  p.grip_pct = now.grip_pct;
  p.linear = linear == 1;
  const uint8_t dry = k.check_mode ? 1 : 0;  // the point a real append would have added
  if (dry ? seq::used() >= seq::kCapacity : !seq::append(s, p)) return Err::storage;
  c.ok_begin();
  c.out.pstr(RA_PSTR(" S:")).u32(s).pstr(RA_PSTR(" points:")).u32(seq::count(s) + dry);
  c.out.pstr(RA_PSTR(" free:")).u32(seq::kCapacity - seq::used() - dry);
  return Err::Ok;
}

Err cmd_M2411(Ctx& c) {
  if (seq::clearing()) return kAgain;
  if (!c.w.has('S')) {
    // One pass over the log's tag bytes (~495 one-byte reads), not a count per sequence.
    uint16_t n[seq::kSequences];
    seq::count_all(n);
    for (uint8_t s = 0; s < seq::kSequences; ++s) {
      c.out.pstr(RA_PSTR("seq S:")).u32(s).pstr(RA_PSTR(" points:")).u32(n[s]).end();
    }
    c.out.pstr(RA_PSTR("store used:")).u32(seq::used()).pstr(RA_PSTR(" free:")).u32(seq::kCapacity - seq::used()).end();
    return Err::Ok;
  }
  uint8_t s;
  Err e = sequence_word(c.w, &s);
  if (e != Err::Ok) return e;
  // A point a call (scratch: [0] log cursor, [1] points printed), and only when its line fits
  // the port's transmit ring: printed in one call, a long sequence (495 points are 30 KB, 2.7 s
  // of wire) waited on the ring so long that the watchdog reset the Mega (a 250-point list
  // did, after 217 points), and no stop or segment could come between.
  if (board::serial_tx_free((board::Port)c.port) < kPointLineMax || jog_before_output()) return kAgain;
  uint16_t cursor = (uint16_t)c.scratch[0];
  seq::Point p;
  if (!seq::next(s, &cursor, &p)) return Err::Ok;
  print_point(c.out, (uint16_t)c.scratch[1], p);
  c.scratch[0] = cursor;
  ++c.scratch[1];
  return kAgain;
}

// scratch: [0] log cursor, [1] loops left, [2] points queued, [3] 1 when point_tool holds the
// point at the cursor. A runs_ik command (a point planned per call, while the points before it
// run): a plan stopped by `!` (Err::aborted) leaves them all as they were.
Err cmd_M2412(Ctx& c) {
  Kernel& k = kernel();
  if (seq::clearing()) return kAgain;
  uint8_t s;
  Err e = sequence_word(c.w, &s);
  if (e != Err::Ok) return e;
  if (c.first_call) {
    float loops = c.w.get_or('L', 1);
    if (loops < 1 || loops > 10000) return Err::bad_value;
    if (seq::count(s) == 0) return Err::no_sequence;
    c.scratch[1] = (uint32_t)loops;
  }
  if (!k.check_mode && k.queue.full()) return kAgain;
  uint16_t cursor = (uint16_t)c.scratch[0];
  seq::Point p;
  if (!seq::next(s, &cursor, &p)) {
    if (--c.scratch[1] == 0) return Err::Ok;
    c.scratch[0] = 0;
    return kAgain;
  }
  kin::Pose& t = point_tool[c.port];
  if (p.linear && !c.scratch[3]) {
    kin::Joints q;
    for (uint8_t j = 0; j < 4; ++j) q.rad[j] = p.joint_rad[j];
    t = kin::forward(kin::default_arm(), q);
    (void)k.planner.tool();  // kept for the plan
    c.scratch[3] = 1;
    return kAgain;  // the plan on the next pass the plan window allows
  }
  motion::MoveRequest m = {};
  m.port = c.port;
  m.linear = p.linear;
  m.feed_per_min = k.feed_per_min;
  m.speed_factor = k.speed_factor;
  m.type_override = motion::kNoOverride;
  m.has = motion::kHasZ | motion::kHasGrip;
  m.z_mm = p.z_mm;
  m.grip_pct = p.grip_pct;
  if (p.linear) {
    m.has |= motion::kHasX | motion::kHasY | motion::kHasR;
    m.x_mm = t.x_mm;
    m.y_mm = t.y_mm;
    m.r_deg = motion::rad_to_deg(t.phi_rad);
  } else {
    m.has |= motion::kHasJoints;
    for (uint8_t j = 0; j < 4; ++j) m.joint_deg[j] = motion::rad_to_deg(p.joint_rad[j]);
  }
  e = k.planner.plan_move(m, k.type_policy, speed_limits(), k.check_mode, &k.queue);
  if (e != Err::Ok) return e;
  c.scratch[0] = cursor;  // only once the point is queued
  c.scratch[3] = 0;
  ++c.scratch[2];
  return kAgain;
}

// One sequence: the kernel loop compacts the log a step per pass (it can take seconds of
// EEPROM writes), so real-time bytes, the other port and motion keep running; an aborted
// M2413 still finishes its clear. scratch[0]: 1 once this port's clear has begun. Check mode:
// the words are checked and the ok comes, but nothing is erased (a dry run writes nothing).
Err cmd_M2413(Ctx& c) {
  uint8_t s = seq::kSequences;
  if (c.w.has('S')) {
    Err e = sequence_word(c.w, &s);
    if (e != Err::Ok) return e;
  }
  if (kernel().check_mode && !c.scratch[0]) return Err::Ok;
  if (!c.scratch[0]) {
    if (seq::clearing()) return kAgain;  // the other port's clear first
    if (s >= seq::kSequences) {
      seq::clear(s);  // all: one header write
      return Err::Ok;
    }
    seq::clear_begin(s);
    c.scratch[0] = 1;
  }
  return seq::clearing() ? kAgain : Err::Ok;
}

}  // namespace app
}  // namespace redarm
