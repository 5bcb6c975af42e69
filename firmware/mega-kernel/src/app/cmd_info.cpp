// Reports and queries: position, status line, firmware info, diagnostics, IK/FK queries,
// line numbering, report intervals, and the Wi-Fi link line from the D1 mini.
#include "app/commands.h"

#include <math.h>

#include "board/pgm.h"
#include "app/dispatch.h"
#include "app/kernel.h"
#include "app/servo_io.h"
#include "board/clock.h"
#include "board/system.h"
#include "motion/queue.h"

namespace redarm {
namespace app {

using proto::Err;
using proto::Out;

namespace {

// The tool's R as shown: phi (the sum of the joints, up to two turns either way) within one
// turn, (-180, 180] as G0's R takes it, at the two decimals printed: -179.999 showed -180.00.
float shown_r_deg(float phi_rad) {
  const float d = motion::rad_to_deg(kin::wrap_angle(phi_rad));
  return d <= -179.995f ? d + 360.0f : d;
}

void print_pose(Out& o, const motion::PlanPose& p) {
  kin::Pose t = kin::forward(kin::default_arm(), p.q);
  o.pstr(RA_PSTR("X:")).fixed(t.x_mm, 2).pstr(RA_PSTR(" Y:")).fixed(t.y_mm, 2).pstr(RA_PSTR(" Z:")).fixed(p.z_mm, 2);
  o.pstr(RA_PSTR(" R:")).fixed(shown_r_deg(t.phi_rad), 2);
  const char kNames[4] = {'A', 'B', 'C', 'D'};
  for (uint8_t j = 0; j < 4; ++j) o.ch(' ').ch(kNames[j]).ch(':').fixed(motion::rad_to_deg(p.q.rad[j]), 2);
  o.pstr(RA_PSTR(" G:")).fixed(p.grip_pct, 0).pstr(RA_PSTR(" type:")).str(kin::type_name(kin::classify(p.q)));
}

void print_measured(Out& o) {
  float deg[4];
  if (!servo_measured(deg)) return;
  const char kNames[4] = {'A', 'B', 'C', 'D'};
  for (uint8_t j = 0; j < 4; ++j) o.pstr(RA_PSTR(" M")).ch(kNames[j]).ch(':').fixed(deg[j], 2);
}

Err interval(Ctx& c, uint16_t* ms) {
  if (!c.w.has('S')) {
    c.ok_begin();
    c.out.pstr(RA_PSTR(" S:")).fixed(*ms / 1000.0f, 2);
    return Err::Ok;
  }
  float s = c.w.get('S');
  if (!(s >= 0.0f && s <= 60.0f)) return Err::bad_value;
  if (s > 0 && s < 0.05f) s = 0.05f;  // 20 Hz at most: status lines cost wire time
  *ms = (uint16_t)(s * 1000.0f + 0.5f);
  return Err::Ok;
}

}  // namespace

void print_status(Out& o) {
  Kernel& k = kernel();
  o.pstr(RA_PSTR("@status state:")).str(state_name(state())).ch(' ');
  print_pose(o, k.exec.now());
  o.pstr(RA_PSTR(" Q:")).u32(k.queue.free_slots()).pstr(RA_PSTR(" F:")).str(k.fault_name);
  o.pstr(RA_PSTR(" P:")).u32(k.exec.blocks_done()).pstr(RA_PSTR(" W:")).u32(k.wifi_state);
  if (k.check_mode) o.pstr(RA_PSTR(" check:1"));
  print_measured(o);
  o.end();
}

void print_position(Out& o) {
  print_pose(o, kernel().planner.pose());
  print_measured(o);
  o.end();
}

Err cmd_M114(Ctx& c) {
  print_position(c.out);
  return Err::Ok;
}

Err cmd_M115(Ctx& c) {
  Out& o = c.out;
  o.pstr(RA_PSTR("FIRMWARE_NAME:redarm FIRMWARE_VERSION:" REDARM_FIRMWARE_VERSION " PROTOCOL_VERSION:"));
  o.u32(REDARM_PROTOCOL_VERSION).pstr(RA_PSTR(" MACHINE_TYPE:redarm-4R-planar LINE_MAX:"));
  o.u32(REDARM_LINE_MAX).pstr(RA_PSTR(" QUEUE:")).u32(motion::kQueueSize);
  o.pstr(RA_PSTR(" RAM_STATIC:")).u32(board::ram_static()).pstr(RA_PSTR(" RAM_FREE:")).u32(board::ram_free_now());
  o.pstr(RA_PSTR(" STACK_MARGIN:")).u32(board::stack_never_used()).end();
  o.pstr(RA_PSTR("Cap:NUMBERED_LINES:1")).end();
  o.pstr(RA_PSTR("Cap:REALTIME_STOP_STATUS:1")).end();
  o.pstr(RA_PSTR("Cap:AUTOREPORT_STATUS:1")).end();
  o.pstr(RA_PSTR("Cap:ADVANCED_OK:1")).end();
  o.pstr(RA_PSTR("Cap:CHECK_MODE:1")).end();
  o.pstr(RA_PSTR("Cap:SEQUENCES:8")).end();
  o.pstr(RA_PSTR("Cap:EEPROM:1")).end();
  return Err::Ok;
}

Err cmd_M122(Ctx& c) {
  Out& o = c.out;
  Kernel& k = kernel();
  herkulex::Bus& b = bus();
  for (uint8_t j = 0; j < b.count(); ++j) {
    const herkulex::ServoState& s = b.servo(j);
    o.pstr(RA_PSTR("servo joint:")).u32(j + 1).pstr(RA_PSTR(" seen:")).u32(s.seen).pstr(RA_PSTR(" status:0x")).hex8(s.status_error);
    o.pstr(RA_PSTR(" detail:0x")).hex8(s.status_detail).pstr(RA_PSTR(" torque:0x")).hex8(s.torque);
    o.pstr(RA_PSTR(" volt:")).fixed(s.voltage_raw * 0.074f, 2).pstr(RA_PSTR(" temp_raw:")).u32(s.temperature_raw);
    o.pstr(RA_PSTR(" count:")).u32(s.count).pstr(RA_PSTR(" fault:")).str(herkulex::error_name(s.fault)).end();
  }
  const herkulex::BusStats& st = b.stats();
  o.pstr(RA_PSTR("bus ready:")).u32(b.ready()).pstr(RA_PSTR(" requests:")).u32(st.requests).pstr(RA_PSTR(" replies:")).u32(st.replies);
  o.pstr(RA_PSTR(" timeouts:")).u32(st.timeouts).pstr(RA_PSTR(" retries:")).u32(st.retries);
  o.pstr(RA_PSTR(" bad_checksums:")).u32(st.bad_checksums).pstr(RA_PSTR(" jogs:")).u32(st.jogs).end();
  for (uint8_t p = 0; p < board::kCommandPorts; ++p) {
    const PortStats& ps = port_stats(p);
    o.pstr(RA_PSTR("port ")).str(p == 0 ? "usb" : "wifi").pstr(RA_PSTR(" lines:")).u32(ps.lines);
    o.pstr(RA_PSTR(" errors:")).u32(ps.errors).pstr(RA_PSTR(" resends:")).u32(ps.resends).pstr(RA_PSTR(" last_n:")).u32(ps.last_n);
    o.pstr(RA_PSTR(" overruns:")).u32(board::serial_rx_overruns((board::Port)p)).end();
  }
  o.pstr(RA_PSTR("memory static:")).u32(board::ram_static()).pstr(RA_PSTR(" free:")).u32(board::ram_free_now());
  o.pstr(RA_PSTR(" stack_margin:")).u32(board::stack_never_used()).pstr(RA_PSTR(" loop_max_us:")).u32(k.loop_max_us);
  o.pstr(RA_PSTR(" segment_hz:")).fixed(k.exec.segment_rate_hz(), 1);
  o.pstr(RA_PSTR(" segment_ik_max_us:")).u32(k.exec.take_ik_max_us());
  o.pstr(RA_PSTR(" segments_paced:")).u32(k.exec.segments_paced());
  o.pstr(RA_PSTR(" line_to_jog_us:")).u32(k.line_to_jog_us);
  o.pstr(RA_PSTR(" jog_call_us:")).u32(k.jog_call_us).pstr(RA_PSTR(" parse_us:")).u32(k.parse_us);
  o.pstr(RA_PSTR(" handler_us:")).u32(k.handler_us).end();
  uint32_t now = board::millis_now();
  if (now != k.loop_since_ms) {
    o.pstr(RA_PSTR("loop passes_per_s:")).u32(k.loop_count * 1000u / (now - k.loop_since_ms)).end();
  }
  k.loop_count = 0;
  k.loop_since_ms = now;
  k.loop_max_us = 0;
  return Err::Ok;
}

Err cmd_M110(Ctx& c) {
  if (!c.w.has('N')) return Err::missing_word;
  float n = c.w.get('N');
  if (n < 0 || n > 99999999.0f) return Err::bad_value;
  set_line_number(c.port, (uint32_t)n);
  return Err::Ok;
}

Err cmd_M113(Ctx& c) { return interval(c, &kernel().busy_interval_ms); }

Err cmd_M154(Ctx& c) {
  Err e = interval(c, &kernel().status_interval_ms);
  kernel().last_status_ms = board::millis_now();
  return e;
}

Err cmd_M2301(Ctx& c) {
  Kernel& k = kernel();
  kin::Pose t = k.planner.tool();
  float x = c.w.get_or('X', t.x_mm), y = c.w.get_or('Y', t.y_mm);
  bool has_phi = c.w.has('R');
  if (has_phi && !(fabsf(c.w.get('R')) <= motion::kMaxAbsRDeg)) return Err::bad_value;
  float phi = has_phi ? motion::deg_to_rad(c.w.get('R')) : t.phi_rad;
  uint8_t policy = c.w.has('T') ? (uint8_t)c.w.get('T') : k.type_policy;
  kin::TypeMask types = 0;  // the fixed-point pieces: ~5 ms where feasible_psi takes ~15
  kin::IkStatus st = kin::feasible_types_fast(kin::default_arm(), x, y, &types);
  kin::Joints q;
  uint32_t t0 = board::micros_now();
  Err e = k.planner.solve_target(x, y, has_phi, phi, policy, &q);
  uint32_t ik_us = board::micros_now() - t0;
  c.ok_begin();
  c.out.pstr(RA_PSTR(" reach:")).u32(e == Err::Ok ? 1 : 0).pstr(RA_PSTR(" types:"));
  bool any = false;
  for (uint8_t ty = 0; ty < 4 && st == kin::IkStatus::Ok; ++ty) {
    if (!((types >> ty) & 1)) continue;
    if (any) c.out.ch(',');
    c.out.str(kin::type_name((kin::SolutionType)ty));
    any = true;
  }
  if (!any) c.out.pstr(RA_PSTR("none"));
  if (e != Err::Ok) {
    c.out.pstr(RA_PSTR(" error:")).u32((uint8_t)e);
    return Err::Ok;
  }
  const char kNames[4] = {'A', 'B', 'C', 'D'};
  for (uint8_t j = 0; j < 4; ++j) c.out.ch(' ').ch(kNames[j]).ch(':').fixed(motion::rad_to_deg(q.rad[j]), 2);
  c.out.pstr(RA_PSTR(" type:")).str(kin::type_name(kin::classify(q)));
  c.out.pstr(RA_PSTR(" us:")).u32(ik_us);
  return Err::Ok;
}

Err cmd_M2302(Ctx& c) {
  kin::Joints q = kernel().planner.pose().q;
  const char kNames[4] = {'A', 'B', 'C', 'D'};
  for (uint8_t j = 0; j < 4; ++j) {
    if (c.w.has(kNames[j])) q.rad[j] = motion::deg_to_rad(c.w.get(kNames[j]));
  }
  kin::Pose t = kin::forward(kin::default_arm(), q);
  c.ok_begin();
  c.out.pstr(RA_PSTR(" X:")).fixed(t.x_mm, 2).pstr(RA_PSTR(" Y:")).fixed(t.y_mm, 2).pstr(RA_PSTR(" R:"));
  c.out.fixed(shown_r_deg(t.phi_rad), 2).pstr(RA_PSTR(" type:")).str(kin::type_name(kin::classify(q)));
  c.out.pstr(RA_PSTR(" limits:")).u32(kin::within_limits(kin::default_arm(), q) ? 1 : 0);
  return Err::Ok;
}

Err cmd_M2304(Ctx& c) {
  if (!c.w.has('S')) return Err::missing_word;
  float s = c.w.get('S');
  if (s != 0 && s != 1) return Err::bad_value;
  kernel().advanced_ok = s == 1;
  return Err::Ok;
}

Err cmd_M2700(Ctx& c) {
  if (!c.w.has('S')) return Err::missing_word;
  float s = c.w.get('S');
  float n = c.w.get_or('C', 0);
  if (s < 0 || s > 2 || n < 0 || n > 255) return Err::bad_value;
  Kernel& k = kernel();
  k.wifi_state = (uint8_t)s;
  k.wifi_clients = (uint8_t)n;
  k.wifi_seen_ms = board::millis_now() | 1;  // 0 means never
  return Err::Ok;
}

}  // namespace app
}  // namespace redarm
