// Per-port stages: assemble a line, check its framing (numbering, checksum), look it up in
// the table, check words and flags, run the handler (again, while it waits), reply once.
#include "app/dispatch.h"

#include <math.h>
#include <string.h>

#include "app/commands.h"
#include "app/kernel.h"
#include "board/pgm.h"
#include "board/clock.h"
#include "board/serial.h"
#include "protocol/early_parse.h"
#include "protocol/gcode.h"
#include "protocol/line_assembler.h"
#include "protocol/out.h"

namespace redarm {
namespace app {

using namespace proto;

namespace {

struct CmdDef {
  char letter;
  uint16_t number;
  uint8_t flags;
  uint32_t words;
  uint32_t type_words;
  uint32_t int_words;
  Handler fn;
};

#define RA_CMD_ROW(l, n, f, w, s, h) \
  {#l[0], n, (uint8_t)(f), word_mask(w), word_mask_of_type(w, 't'), word_mask_of_type(w, 'i'), &cmd_##l##n},
const CmdDef kTable[] RA_PROGMEM = {REDARM_COMMANDS(RA_CMD_ROW)};
#undef RA_CMD_ROW
constexpr uint8_t kTableSize = sizeof(kTable) / sizeof(kTable[0]);

#define RA_ERR_TEXT(code, name, text, meaning) const char kErrText_##name[] RA_PROGMEM = text;
REDARM_ERRORS(RA_ERR_TEXT)
#undef RA_ERR_TEXT
struct ErrRow {
  uint8_t code;
  const char* text;
};
#define RA_ERR_ROW(code, name, text, meaning) {code, kErrText_##name},
const ErrRow kErrRows[] RA_PROGMEM = {REDARM_ERRORS(RA_ERR_ROW)};
#undef RA_ERR_ROW

constexpr uint8_t kBytesPerPass = 96;
// A command that runs the IK (kIk: a G1's checks up to about 7 ms on the AVR, a Cartesian
// G0's 2, a type change's 9) starts only when the executor's next jog is not due sooner than
// this: started just before a segment of the line that runs, it held that segment up (14.8 ms
// between two S_JOGs while a host streamed G1 lines, against the servos' 11.2 ms period).
// When a jog falls due all the same, it goes out from the IK's polls (ik_sends_due_jogs).
constexpr int32_t kPlanWindowUs = 8000;

// A jog due within the plan window, or due already: the executor sends it later in this
// pass, and a command started first would make it later still.
// A segment worked out ahead needs only its jog, which the IK's polls send (they look 3 ms
// ahead, kWithinIkEarlyUs): the IK waits for less, 5 ms, so that its first poll comes in
// time. With the full window, a line whose segments take over 3.2 ms of IK each (sliding
// along a limit: up to 6.6) never left one, and a G0, G1 or M2301 sent meanwhile waited
// for the line's end (1.2 to 9.2 s).
constexpr int32_t kReadyWindowUs = 5000;
bool jog_due_soon() {
  const motion::Executor& x = kernel().exec;
  return x.jog_due_within(board::micros_now(), x.next_jog_ready() ? kReadyWindowUs : kPlanWindowUs);
}

struct PortState {
  LineAssembler lines;
  bool pending;
  bool first_call;
  bool abort;
  CmdDef def;
  ParsedLine parsed;
  EarlyParse early;  // of the line being received, into `parsed` (never while pending)
  uint32_t scratch[4];
  uint32_t busy_ms;
  PortStats stats;
};
PortState ports[board::kCommandPorts];

// Linear search reading only the code from flash; the row is copied once found. The last
// row found is kept: the parser asks for its type letters, then the dispatcher for the row.
CmdDef last_found;
bool find(char letter, uint16_t number, CmdDef* out) {
  if (last_found.fn && last_found.letter == letter && last_found.number == number) {
    *out = last_found;
    return true;
  }
  for (uint8_t i = 0; i < kTableSize; ++i) {
    if ((char)ra_pgm_byte(&kTable[i].letter) != letter) continue;
    if (ra_pgm_word(&kTable[i].number) != number) continue;
    ra_memcpy_pgm(&last_found, &kTable[i], sizeof(last_found));
    *out = last_found;
    return true;
  }
  return false;
}

uint32_t type_letters_for(char letter, uint16_t number) {
  CmdDef d;
  return find(letter, number, &d) ? d.type_words : 0;
}

// M112, the emergency stop: it never waits for a jog and never sends one mid-way.
bool is_emergency_stop(const CmdDef& d) { return d.letter == 'M' && d.number == 112; }

}  // namespace

void print_err_text(Out& o, Err e) {
  for (uint8_t i = 0; i < sizeof(kErrRows) / sizeof(kErrRows[0]); ++i) {
    ErrRow r;
    ra_memcpy_pgm(&r, &kErrRows[i], sizeof(r));
    if (r.code == (uint8_t)e) {
      o.pstr(r.text);
      return;
    }
  }
}

namespace {

// From the first numbered line, or M110: damaged lines carry resend:, and a real-time byte
// counts only between lines.
void enter_numbered_mode(uint8_t port, PortState& p) {
  if (p.stats.numbered) return;
  p.stats.numbered = true;
  board::serial_set_strict_realtime((board::Port)port, true);
}

bool needs_resend(Err e) { return e == Err::checksum || e == Err::line_number || e == Err::no_checksum; }

// A final reply changes nothing the executor uses: a segment that falls due while it waits
// for transmit space goes out from the wait. 300 error replies to a noise flood on one port
// used to hold the other port's line up to 90 ms between two segments.
struct JogsWhileReplying {
  JogsWhileReplying() { reports_may_run_jogs(true); }
  ~JogsWhileReplying() { reports_may_run_jogs(false); }
};

void reply_error(uint8_t port, PortState& p, Err e) {
  const JogsWhileReplying jogs;
  Out o(port);
  o.pstr(RA_PSTR("error:")).u32((uint8_t)e).ch(' ');
  // Damaged lines of a numbered stream are resent too: they may have been anything.
  if (needs_resend(e) || (p.stats.numbered && (e == Err::bad_character || e == Err::overflow ||
                                               e == Err::line_too_long))) {
    o.pstr(RA_PSTR("resend:")).u32(p.stats.last_n + 1).ch(' ');
    ++p.stats.resends;
  }
  print_err_text(o, e);
  o.end();
  ++p.stats.errors;
}

void reply_ok(uint8_t port, PortState& p, bool started) {
  const JogsWhileReplying jogs;
  Out o(port);
  if (!started) o.pstr(RA_PSTR("ok"));
  if (kernel().advanced_ok) {
    o.pstr(RA_PSTR(" N:")).u32(p.stats.last_n).pstr(RA_PSTR(" Q:")).u32(kernel().queue.free_slots());
  }
  o.end();
}

void finish(uint8_t port, PortState& p, Err e, bool ok_started) {
  p.pending = false;
  p.abort = false;
  if (e == Err::Ok) {
    reply_ok(port, p, ok_started);
  } else {
    if (ok_started) Out(port).end();  // never leave a half "ok" line: close it first
    reply_error(port, p, e);
  }
}

void run(uint8_t port, PortState& p) {
  Kernel& k = kernel();
  const CmdDef& d = p.def;
  // Ended by a fault latched meanwhile (M400 during the move, M999 whose clear found the cause
  // still there): error:17 says which, not the aborted of ! and M112.
  if (p.abort && !p.first_call) return finish(port, p, k.faulted ? Err::fault : Err::aborted, false);
  p.abort = false;
  if ((k.stopped || k.faulted) && !(d.flags & kStoppedOk)) {
    return finish(port, p, k.faulted ? Err::fault : Err::stopped, false);
  }
  if (p.first_call) {
    if ((d.flags & kTorque) && !k.torque_on && !k.check_mode) {
      return finish(port, p, Err::motors_off, false);
    }
    if ((d.flags & kQueued) && !k.check_mode && k.queue.full()) return;  // held: no slot
    // Any other command waits for a jog due very soon (M114's report is ~3.6 ms; most take
    // far less), but M112: an emergency stop never waits.
    if (!is_emergency_stop(d) && jog_before_output()) return;
    if ((d.flags & kSync) && (k.exec.active() || !k.queue.empty())) return;  // held
  }
  // Not the first call only: a waiting runs_ik command plans on later calls too (M2412, a
  // point per call, while the points before it run).
  if ((d.flags & kIk) && !k.check_mode && jog_due_soon()) return;  // held: a jog first
  Ctx c = {port, p.parsed.words, Out(port), p.first_call, p.scratch, false};
  uint32_t t_fn = board::micros_now();
  // A jog due while the IK runs goes out from its polls.
  ik_sends_due_jogs((d.flags & kIk) && k.exec.active() && !k.check_mode);
  // A report (nothing queued, synced or solved; not M112's stop) may send a due segment from
  // a wait for transmit space.
  const bool report = !(d.flags & (kQueued | kSync | kIk)) && !is_emergency_stop(d);
  reports_may_run_jogs(report);
  Err e = d.fn(c);
  reports_may_run_jogs(false);
  ik_sends_due_jogs(false);
  if (e == Err::Ok && (d.flags & kQueued)) kick_motion();
  kernel().handler_us = board::micros_now() - t_fn;
  p.first_call = false;
  if (e == kAgain) return;
  finish(port, p, e, c.ok_started);
}

void handle_line(uint8_t port, PortState& p, LineAssembler::Event ev, uint32_t now_ms) {
  ++p.stats.lines;
  kernel().line_end_us = board::micros_now();
  if (ev != LineAssembler::kLine) {
    reply_error(port, p,
                ev == LineAssembler::kTooLong ? Err::line_too_long
                : ev == LineAssembler::kBadChar ? Err::bad_character : Err::overflow);
    return;
  }
  ParsedLine& L = p.parsed;
  Err perr;
  if (!early_finish(&p.early, &L, p.lines.text(), &perr)) {
    char text[REDARM_LINE_MAX + 1];
    strcpy(text, p.lines.text());  // NUL-terminated by the assembler at the line end
    perr = parse_line(text, &L, type_letters_for);
  }
  kernel().parse_us = board::micros_now() - kernel().line_end_us;
  // Framing first: a damaged numbered line is resent, whatever else is wrong with it.
  if (L.numbered) enter_numbered_mode(port, p);
  if (L.has_checksum && !L.checksum_ok) return reply_error(port, p, Err::checksum);
  if (L.numbered && !L.has_checksum) return reply_error(port, p, Err::no_checksum);
  // A checksum without a line number (as Marlin: "No Line Number with checksum"): its N was
  // damaged ("N-1", "Nx7"), so the line is resent rather than refused as a bad command.
  if (L.has_checksum && !L.numbered) return reply_error(port, p, Err::line_number);
  if (L.numbered) {
    bool is_m110 = perr == Err::Ok && L.letter == 'M' && L.number == 110;
    if (!is_m110 && L.line_number != p.stats.last_n + 1) {
      return reply_error(port, p, Err::line_number);
    }
    p.stats.last_n = L.line_number;
    if (is_m110 && !L.words.has('N')) {
      L.words.present |= (uint32_t)1 << ('N' - 'A');
      L.words.value['N' - 'A'] = (float)L.line_number;
    }
  }
  if (perr != Err::Ok) return reply_error(port, p, perr);
  if (L.letter == 0) return reply_ok(port, p, false);  // empty line or comment
  if (!find(L.letter, L.number, &p.def)) return reply_error(port, p, Err::unknown_command);
  if (L.words.present & ~p.def.words) return reply_error(port, p, Err::bad_word);
  // Walk only the present integer words, one shift per letter (a variable 32-bit shift per
  // letter cost ~200 us per line on the AVR).
  uint32_t ints = p.def.int_words & L.words.present;
  for (uint8_t i = 0; ints; ++i, ints >>= 1) {
    if (ints & 1) {
      float v = L.words.value[i];
      if (v != floorf(v)) return reply_error(port, p, Err::bad_value);
    }
  }
  p.pending = true;
  p.first_call = true;
  p.abort = false;
  memset(p.scratch, 0, sizeof(p.scratch));
  p.busy_ms = now_ms;
  run(port, p);
}

}  // namespace

void dispatch_begin() {
  for (PortState& p : ports) {
    p.lines.reset();
    early_reset(&p.early);
    p.pending = false;
    memset(&p.stats, 0, sizeof(p.stats));
  }
}

// The work of dispatch_port, kept out of line: an idle port (most passes) then costs a few
// checks instead of this function's prologue (~23 us per port and pass on the AVR).
__attribute__((noinline)) bool dispatch_work(uint8_t port, uint32_t now_ms);

bool dispatch_port(uint8_t port, uint32_t now_ms) {
  PortState& p = ports[port];
  // An overflow is a kLostByte in the ring, before the next byte that fitted.
  if (!p.pending && board::serial_rx_used((board::Port)port) == 0) return p.lines.length() > 0;
  return dispatch_work(port, now_ms);
}

bool dispatch_work(uint8_t port, uint32_t now_ms) {
  PortState& p = ports[port];
  if (p.pending) {
    run(port, p);
    if (p.pending) {
      uint16_t every = kernel().busy_interval_ms;
      if (every && now_ms - p.busy_ms >= every && !jog_before_output()) {
        p.busy_ms = now_ms;
        Out o(kToBoth);
        o.pstr(RA_PSTR("@busy port:")).str(port == board::kPortUsb ? "usb" : "wifi").pstr(RA_PSTR(" cmd:"));
        o.ch(p.def.letter).u32(p.def.number).end();
      }
      // A waiting command (M400 during a move...) is not input: polls go on meanwhile.
      return p.lines.length() > 0 || board::serial_rx_used((board::Port)port) > 0;
    }
  }
  // Before the reads: a line end that comes in meanwhile sets it again (at worst one more
  // call that finds nothing).
  board::serial_clear_line_end((board::Port)port);
  for (uint8_t i = 0; i < kBytesPerPass && !p.pending; ++i) {
    int16_t c = board::serial_read((board::Port)port);
    if (c < 0) break;
    // Bytes were lost here (the ISR marks the place): this line is damaged.
    if (c == board::kLostByte) {
      p.lines.mark_overflow();
      continue;
    }
    LineAssembler::Event ev = p.lines.feed((uint8_t)c);
    if (ev == LineAssembler::kNone) {
      // A word may be complete: parse it now rather than after the newline.
      if (c == ' ' || c == '\t') early_advance(&p.early, &p.parsed, p.lines.partial(), type_letters_for);
    } else {
      uint8_t queued = kernel().queue.count();
      handle_line(port, p, ev, now_ms);
      early_reset(&p.early);
      // A move for an idle executor: end the pass so its jog goes out before the next line.
      if (kernel().queue.count() > queued && !kernel().exec.active()) break;
    }
  }
  return p.lines.length() > 0 || board::serial_rx_used((board::Port)port) > 0;
}

void dispatch_line_ends(uint32_t now_ms) {
  for (uint8_t port = 0; port < board::kCommandPorts; ++port) {
    if (!ports[port].pending && board::serial_line_end((board::Port)port)) dispatch_work(port, now_ms);
  }
}

void dispatch_abort_waiting() {
  for (PortState& p : ports) {
    if (p.pending) p.abort = true;
  }
}

const PortStats& port_stats(uint8_t port) { return ports[port].stats; }
// M110 starts a numbered stream (the usual "M110 N0" is unnumbered itself): a damaged first
// line N1 got a bare error:4 or 25, with no resend: for the host to act on.
void set_line_number(uint8_t port, uint32_t n) {
  ports[port].stats.last_n = n;
  enter_numbered_mode(port, ports[port]);
}

}  // namespace app
}  // namespace redarm
