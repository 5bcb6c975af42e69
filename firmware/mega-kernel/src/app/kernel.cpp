// The kernel loop: real-time bytes, both command ports, the executor, the servo bus, faults,
// FT90M pulses, LEDs and periodic reports. Nothing here waits.
#include "app/kernel.h"

#include <string.h>

#include "app/commands.h"
#include "board/pgm.h"
#include "app/brake.h"
#include "app/dispatch.h"
#include "app/servo_io.h"
#include "board/clock.h"
#include "board/leds.h"
#include "board/pwm.h"
#include "board/serial.h"
#include "board/system.h"
#include "common/float_bits.h"
#include "motion/ft90m.h"
#include "protocol/out.h"
#include "settings/seq_clear.h"
#include "settings/sequences.h"
#include "settings/settings.h"

namespace redarm {
namespace app {
namespace {

Kernel the_kernel;
uint32_t heartbeat_ms;
bool blink;  // toggles with the heartbeat, every 500 ms: no 32-bit division in every pass
constexpr uint32_t kWifiTimeoutMs = 15000;
// The IK's abort poll: a `!` on either command port makes a long search give way (the loop
// then takes the byte and stops as usual). While a move is planned, the jogs due go out from
// it (run_due_jog_within_ik).
bool jogs_within_ik = false, within_ik_busy = false;
void run_due_jog_within_ik();
bool stop_requested() {
  if ((board::serial_peek_realtime(board::kPortUsb) | board::serial_peek_realtime(board::kPortWifi)) &
      (board::kRtStop | board::kRtEmergency))
    return true;
  if (jogs_within_ik) run_due_jog_within_ik();
  return false;
}

// A planner's IK while the arm moves (a refused target's proof by the float selector, tens
// of ms; a type change's check, 9) runs to its end, and each jog due meanwhile goes out from
// its polls: waited for to its time, then sent as the loop would, with the segments' IK on
// held psi only (the search's state is the planner's). The IK used to give way to each jog
// and start again after it instead: one that did not fit between two jogs was answered only
// when the line had ended (a G1 refused 3.5 s after it was sent; now 0.16 s), and the jogs
// came up to 0.35 ms late from the way out of the IK. Looked for this long before it is
// due: the float code's longest stretches between two polls are about 2.2 ms.
constexpr int32_t kWithinIkEarlyUs = 3000;
void run_due_jog_within_ik() {
  Kernel& k = the_kernel;
  if (within_ik_busy || !k.exec.jog_due_within(board::micros_now(), kWithinIkEarlyUs)) return;
  within_ik_busy = true;
  while (!k.exec.jog_due_within(board::micros_now(), 1)) {
  }
  // Until it went out: the executor's own test of the time (in float ms) may say "not yet"
  // for a few microseconds more; a segment it cannot work out here leaves it due at once.
  for (uint8_t i = 0; i < 64 && k.exec.jog_due_within(board::micros_now(), 1); ++i)
    k.exec.update_within_ik(board::micros_now(), &k.queue);
  if (bus().jog_waiting()) bus().update(board::micros_now());
  within_ik_busy = false;
}

// While a report waits for transmit-ring space (M122's 767 bytes against a 256-byte ring are
// about 45 ms of wire), a segment that falls due goes out from the wait. Only while a report
// is printed (reports_may_run_jogs): nothing is mid-way through the kernel's state then.
bool tx_jogs_on = false, tx_jogs_busy = false;
void run_due_jog_from_tx_wait() {
  Kernel& k = the_kernel;
  if (!tx_jogs_on || tx_jogs_busy) return;
  const bool due = k.exec.jog_due_within(board::micros_now(), 1);
  if (!due && !bus().jog_waiting()) return;
  tx_jogs_busy = true;
  if (due) k.exec.update(board::micros_now(), &k.queue);
  // A jog queued behind a transaction (a servo read in flight) goes when its reply is in.
  if (bus().jog_waiting()) bus().update(board::micros_now());
  tx_jogs_busy = false;
}

// A status line to a port (or kToBoth), a due segment sent from its transmit waits.
void status_line_to(uint8_t port) {
  proto::Out o(port);
  reports_may_run_jogs(true);
  print_status(o);
  reports_may_run_jogs(false);
}

// `?` answered at once, unless a jog is due first (then right after it: at most a segment).
void print_owed_status() {
  Kernel& k = the_kernel;
  if (!k.status_owed || jog_before_output()) return;
  for (uint8_t port = 0; port < board::kCommandPorts; ++port) {
    if (k.status_owed & (1u << port)) status_line_to(port);
  }
  k.status_owed = 0;
}

void report_runtime_error(proto::Err e, uint8_t port) {
  proto::Out o(proto::kToBoth);
  o.pstr(RA_PSTR("@error code:")).u32((uint8_t)e).pstr(RA_PSTR(" port:")).str(port == 0 ? "usb" : "wifi");
  o.pstr(RA_PSTR(" text:"));
  print_err_text(o, e);
  o.end();
  stop_motion("error", false);
}

void take_faults() {
  herkulex::Fault f;
  while (bus().take_fault(&f)) {
    proto::Out o(proto::kToBoth);
    o.pstr(RA_PSTR("@fault joint:")).u32(f.joint + 1).pstr(RA_PSTR(" id:")).u32(f.id);
    o.pstr(RA_PSTR(" error:")).str(herkulex::error_name(f.error));
    o.pstr(RA_PSTR(" status:0x")).hex8(f.status_error).pstr(RA_PSTR(" detail:0x")).hex8(f.status_detail).end();
    latch_fault(f.joint, herkulex::error_name(f.error));
  }
}

// Pulses follow the executed pose; recomputed only when it (or the motors' state) changed.
void apply_pwm() {
  // Unchanged is tested on the bits (two float compares were ~120 cycles of every pass, and
  // so of the wait for a line's newline to be seen); a pulse recomputed for -0 vs +0 is the same.
  static uint32_t last_z = 0xFFFFFFFFu, last_g = 0xFFFFFFFFu;  // NaN bits no pose has
  static bool last_on = false;
  Kernel& k = the_kernel;
  const motion::PlanPose& p = k.exec.now();
  const uint32_t z = float_bits(p.z_mm), g = float_bits(p.grip_pct);
  if (z == last_z && g == last_g && k.torque_on == last_on) return;
  last_z = z;
  last_g = g;
  last_on = k.torque_on;
  const settings::Settings& s = settings::current();
  board::pwm_set_us(board::kPwmZ, k.torque_on ? motion::z_to_us(s, p.z_mm) : 0);
  board::pwm_set_us(board::kPwmGripper, k.torque_on ? motion::grip_to_us(s, p.grip_pct) : 0);
}

void update_leds(uint32_t now_ms) {
  Kernel& k = the_kernel;
  if (now_ms - heartbeat_ms >= 500) {
    heartbeat_ms = now_ms;
    blink = !blink;
    board::led_set(board::kLedHeartbeat, !board::led_get(board::kLedHeartbeat));
  }
  board::led_set(board::kLedMotors, k.torque_on);
  board::led_set(board::kLedFault, k.faulted || (k.stopped && blink));
  bool wifi_fresh = k.wifi_seen_ms && now_ms - k.wifi_seen_ms < kWifiTimeoutMs;
  board::led_set(board::kLedWifi, wifi_fresh && (k.wifi_state == 2 || (k.wifi_state == 1 && blink)));
}

}  // namespace

Kernel& kernel() { return the_kernel; }

const char* state_name(State s) {
  switch (s) {
    case State::Idle: return "idle";
    case State::Moving: return "moving";
    case State::Holding: return "holding";
    case State::Stopped: return "stopped";
    default: return "fault";
  }
}

State state() {
  Kernel& k = the_kernel;
  if (k.faulted) return State::Fault;
  if (k.stopped) return State::Stopped;
  if (k.exec.active() || !k.queue.empty()) return State::Moving;
  return k.torque_on ? State::Holding : State::Idle;
}

const motion::SpeedLimits& speed_limits() {
  const settings::Settings& s = settings::current();
  // The per-joint rates cost four divisions (~130 us on the AVR, on every move): kept until
  // the speed settings change. The tests on the bits (memcmp's and a float compare's
  // answers; ~250 cycles less on every move): +0 is the only zero fill_joint_rates writes.
  static motion::SpeedLimits l = {};
  bool same = float_bits(l.joint_ms_per_rad[0]) != 0;
  for (uint8_t j = 0; j < 4; ++j)
    same = same && float_bits(l.joint_deg_s[j]) == float_bits(s.max_speed_deg_s[j]);
  if (!same) {
    memcpy(l.joint_deg_s, s.max_speed_deg_s, sizeof(l.joint_deg_s));
    motion::fill_joint_rates(&l);
  }
  l.z_mm_s = s.z_speed_mm_s;
  l.grip_pct_s = 200.0f;  // the FT90M's 0.125 s/60 deg: full travel in about half a second
  return l;
}

namespace {

// Reads made after the stop in which every servo is at rest (or 300 ms, as M400 waits at
// most): the planned pose then follows them, so that M114 and @status show where the arm
// holds (0.5 to 1.4 degrees off before, until M999). Nothing moves: the state is stopped.
constexpr uint32_t kStopRestWaitUs = 300000;
void resync_after_stop() {
  Kernel& k = the_kernel;
  const uint32_t since = k.resync_after_stop_us;
  if (k.check_mode || k.exec.active() || !k.queue.empty()) {
    k.resync_after_stop_us = 0;
    return;
  }
  if (servo_settled_since(since) ||
      (int32_t)(board::micros_now() - since) > (int32_t)kStopRestWaitUs) {
    if (k.stopped) resync_pose();
    k.resync_after_stop_us = 0;
    return;
  }
  k.want_fresh = true;
}

}  // namespace

void stop_motion(const char* reason, bool brake) {
  Kernel& k = the_kernel;
  k.exec.stop(&k.queue);
  k.planner.reset(k.exec.now());
  k.stopped = true;
  if (!k.check_mode) k.resync_after_stop_us = board::micros_now() | 1u;
  dispatch_abort_waiting();
  if (brake) brake_start();
  proto::Out(proto::kToBoth).pstr(RA_PSTR("@stop reason:")).str(reason).end();
}

void latch_fault(uint8_t joint, const char* name) {
  Kernel& k = the_kernel;
  k.exec.stop(&k.queue);
  k.planner.reset(k.exec.now());
  k.faulted = true;
  k.fault_joint = joint;
  strncpy(k.fault_name, name, sizeof(k.fault_name) - 1);
  k.fault_name[sizeof(k.fault_name) - 1] = 0;
  dispatch_abort_waiting();
}

void reports_may_run_jogs(bool on) { tx_jogs_on = on; }

bool jog_before_output() {
  return the_kernel.exec.jog_due_within(board::micros_now(), kOutputWindowUs);
}

void ik_sends_due_jogs(bool on) { jogs_within_ik = on; }

void kick_motion() {
  Kernel& k = the_kernel;
  if (k.exec.active() || k.queue.empty()) return;
  k.exec.update(board::micros_now(), &k.queue);
}

void begin() {
  board::leds_begin();
  board::pwm_begin();
  board::serial_begin(board::kPortUsb, 115200);
  board::serial_begin(board::kPortWifi, 115200);
  board::serial_begin(board::kPortBus, 115200);
  Kernel& k = the_kernel;
  settings::LoadResult lr = settings::load(&settings::current());
  const settings::LoadResult sr = seq::begin();
  k.torque_on = k.stopped = k.faulted = k.check_mode = k.relative = k.advanced_ok = false;
  k.type_policy = motion::kPolicyAny;
  k.feed_per_min = 3000.0f;
  k.speed_factor = 1.0f;
  k.status_interval_ms = 0;
  k.busy_interval_ms = 2000;
  k.wifi_state = 0;
  k.wifi_seen_ms = 0;
  strcpy(k.fault_name, "none");
  k.queue.clear();
  k.loop_max_us = 0;
  k.want_fresh = false;
  k.status_owed = 0;
  motion::PlanPose home = {};
  home.z_mm = motion::z_home_mm();
  home.grip_pct = motion::grip_home_pct();
  k.planner.reset(home);
  k.exec.reset(home);
  k.exec.set_sink(&joint_sink());
  k.exec.set_limits(&speed_limits());  // refreshed in place when M203 changes them
  dispatch_begin();
  servo_begin(board::micros_now());
  kin::set_ik_abort_poll(stop_requested);
  board::serial_set_tx_wait_hook(run_due_jog_from_tx_wait);
  proto::Out o(proto::kToBoth);
  o.pstr(RA_PSTR("@boot FIRMWARE_NAME:redarm FIRMWARE_VERSION:" REDARM_FIRMWARE_VERSION " PROTOCOL_VERSION:"));
  o.u32(REDARM_PROTOCOL_VERSION).pstr(RA_PSTR(" reset:")).str(board::reset_cause_name(board::reset_cause()));
  o.pstr(RA_PSTR(" settings:")).str(settings::load_result_name(lr)).end();
  if (lr != settings::LoadResult::Ok) {
    o.pstr(RA_PSTR("@warn settings:defaults reason:")).str(settings::load_result_name(lr)).end();
  }
  // An invalid log header starts an empty log: blank on a new board, crc when points are lost.
  if (sr != settings::LoadResult::Ok) {
    o.pstr(RA_PSTR("@warn sequences:empty reason:")).str(settings::load_result_name(sr)).end();
  }
  kin::prepare_fast_ik(kin::default_arm());  // not in the first Cartesian G0's latency
  board::watchdog_begin();
}

void step() {
  Kernel& k = the_kernel;
  uint32_t t0 = board::micros_now();
  uint32_t now_ms = board::millis_now();
  board::watchdog_kick();
  for (uint8_t port = 0; port < board::kCommandPorts; ++port) {
    uint8_t rt = board::serial_take_realtime((board::Port)port);
    if (rt & board::kRtStop) stop_motion("stop", false);
    if (rt & board::kRtEmergency) {
      stop_motion("M112", true);
      if (k.m112_early[port] < 255) ++k.m112_early[port];
    }
    if (rt & board::kRtStatus) k.status_owed |= (uint8_t)(1u << port);
  }
  print_owed_status();
  bool pending = dispatch_port(board::kPortUsb, now_ms);
  pending = dispatch_port(board::kPortWifi, now_ms) || pending;
  uint32_t now_us = board::micros_now();
  // An idle executor with nothing queued returns at once, but its call alone (the prologue of
  // a large function) is ~250 cycles of every idle pass: skipped then.
  if (k.exec.active() || !k.queue.empty()) k.exec.update(now_us, &k.queue);
  proto::Err e;
  uint8_t port;
  if (k.exec.take_error(&e, &port)) report_runtime_error(e, port);
  print_owed_status();  // right after a jog: a segment's gap ahead
  // Between the stages below, a line that ended for an idle arm is taken at once (one byte
  // test when none did): its jog does not wait for the pass's next read of the port.
  if (dispatch_line_end_seen() && !k.exec.active()) dispatch_line_ends(now_ms);
  if (k.resync_after_stop_us) resync_after_stop();
  PollNeeds needs = {k.exec.active(), pending, k.want_fresh,
                     k.exec.active() ? k.exec.next_due_us() : 0};
  k.want_fresh = false;
  servo_update(now_us, needs);
  take_faults();
  // Once more, after the bus work: a segment that fell due during it goes out now rather than
  // a whole pass later (between segments the call is an integer test).
  if (k.exec.active()) k.exec.update(board::micros_now(), &k.queue);
  if (!k.exec.active()) {
    // A line that ended during the bus work above (a reply taken in: ~0.1 ms) is taken now
    // rather than a pass later: for an idle arm its jog goes out that much sooner.
    dispatch_port(board::kPortUsb, now_ms);
    dispatch_port(board::kPortWifi, now_ms);
  }
  brake_service(now_ms);
  if (seq::clearing()) seq::clear_step();  // M2413 S<n>: one EEPROM byte at most per pass
  apply_pwm();
  if (dispatch_line_end_seen() && !k.exec.active()) dispatch_line_ends(now_ms);
  update_leds(now_ms);
  if (dispatch_line_end_seen() && !k.exec.active()) dispatch_line_ends(now_ms);
  if (k.status_interval_ms && now_ms - k.last_status_ms >= k.status_interval_ms &&
      !jog_before_output()) {
    k.last_status_ms = now_ms;
    status_line_to(proto::kToBoth);
  }
  k.planner.prepare();  // after the pass's jogs: off the next Cartesian G0's path
  uint32_t dt = board::micros_now() - t0;
  if (dt > k.loop_max_us) k.loop_max_us = dt;
  ++k.loop_count;
}

}  // namespace app
}  // namespace redarm
