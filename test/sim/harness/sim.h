// Shared state of the virtual robot harness: the simulated MCU and the pieces wired to it.
#pragma once

#include <stdint.h>
#include <stdio.h>

#include <sim_avr.h>

namespace vr {

constexpr uint32_t kCpuHz = 16000000;

// One UART of the MCU with a host-side byte source (a pty or the servo bus) paced at the
// UART's own baud rate in simulated time.
struct UartPort {
  char name;              // '0', '1', '2'
  const char* label;      // "usb", "bus", "wifi" (the trace's port names)
  uint16_t reg_base;      // UCSRnA data address; B = +1, C = +2, UBRRnL = +4, UBRRnH = +5
  int master_fd = -1;     // pty master (host side), -1 for the bus
  int slave_fd = -1;      // kept open so the pty survives clients coming and going
  char pty_path[128] = {0};
  uint8_t rx_ring[8192];  // host -> MCU bytes waiting for their slot on the wire
  uint32_t rx_head = 0, rx_tail = 0;
  uint64_t next_rx_cycle = 0;
  bool xoff = true;  // simavr's input FIFO full (or receiver not yet enabled)
  uint64_t rx_bytes = 0, tx_bytes = 0, tx_dropped = 0;
  // MCU -> host bytes not yet taken by the pty: a ring of 1 MB, so a slow reader loses nothing
  // (if nobody reads at all, the oldest bytes go first)
  static constexpr uint32_t kTxRing = 1u << 20;
  uint8_t* tx_ring = nullptr;
  uint32_t tx_head = 0, tx_tail = 0;
  avr_irq_t* irq_input = nullptr;
};

inline uint32_t ring_count(const UartPort& p) { return p.rx_head - p.rx_tail; }
inline uint32_t ring_space(const UartPort& p) { return sizeof(p.rx_ring) - ring_count(p); }
inline void ring_push(UartPort& p, uint8_t b) { p.rx_ring[p.rx_head++ % sizeof(p.rx_ring)] = b; }

struct Options {
  const char* elf = nullptr;
  bool fast = false;
  int gdb_port = 0;
  bool gdb_wait = false;
  const char* trace = nullptr;    // file path, or "unix:PATH" for a listening socket
  const char* control = nullptr;  // unix socket path for live commands
  const char* script = nullptr;   // file of "T_S command" lines
  const char* link_usb = nullptr; // optional symlinks to the ptys
  const char* link_wifi = nullptr;
  const char* servo_ids = "1,2,3,4";
  const char* arm = nullptr;      // config/arm.json for the FT90M calibration
  const char* eeprom = nullptr;   // EEPROM image loaded at start, saved at exit
  const char* profile = nullptr;  // "NAME=0xADDR,..." functions to time (byte addresses)
  double stop_after_s = 0;        // simulated seconds, 0 = run until killed
  bool halt_stays = false;
  bool exact_timers = false;
  double joint_hz = 100;          // joint trace sampling rate      // keep simulating timers nothing observes        // after a crash or halt: stay halted instead of resetting
  int verbose = 0;
};

struct Sim {
  avr_t* avr = nullptr;
  Options opt;
  UartPort usb, bus, wifi;
  uint64_t idle_cycles = 0;  // cycles the MCU spent asleep
  uint64_t resets = 0;
  const char* pending_reset_cause = nullptr;
  double t_s() const { return (double)avr->cycle / (double)kCpuHz; }
};

extern Sim g_sim;

// uart_ports.cpp
bool uart_setup(Sim& s, UartPort& p, bool with_pty, char* err, int errlen);
void uart_tick(Sim& s, UartPort& p);     // every service tick: push due bytes into the MCU
void uart_host_io(Sim& s, UartPort& p);  // every host service: read pty, flush output
void uart_after_reset(Sim& s, UartPort& p);
void uart_push_from_model(UartPort& p, const uint8_t* bytes, int n);
uint32_t uart_byte_cycles(const Sim& s, const UartPort& p);

// trace.cpp
bool trace_open(const char* spec, char* err, int errlen);
void trace_event(const char* kind, const char* fields_fmt, ...)
    __attribute__((format(printf, 2, 3)));
void trace_uart(const char* port, const char* dir, uint8_t byte);
void trace_flush();
void trace_poll();  // accept socket clients
void trace_close();
const char* trace_where();

// pins.cpp: LEDs, FT90M pulse widths, bench markers
void pins_setup(Sim& s);
void pins_tick(Sim& s);

// bus.cpp: the HerkuleX servos on UART1
bool bus_setup(Sim& s, const char* ids, char* err, int errlen);
void bus_tick(Sim& s);
void bus_after_reset(Sim& s);
// Runs one fault-injection command ("servo 2 silent", ...); false + message if malformed.
bool bus_command(Sim& s, const char* cmd, char* msg, int msglen);

// control.cpp: scripted and live commands
bool control_setup(Sim& s, char* err, int errlen);
bool control_schedule(Sim& s, const char* line, char* err, int errlen);  // "T_S command"
void control_tick(Sim& s);  // run due scheduled commands
void control_host_io(Sim& s);
bool run_command(Sim& s, const char* cmd, char* reply, int replylen);

// profile.cpp: function cycle counts and the stack watermark
bool profile_setup(Sim& s, const char* spec, char* err, int errlen);
void profile_probes(Sim& s);
extern int g_probe_count;
extern uint16_t g_min_sp;
extern uint16_t g_last_sp, g_shadow_top_sp;  // SP after the last step; the open call's SP
extern uint32_t g_last_pc;
extern uint8_t g_sp_half_steps;  // non-zero while gcc writes SP's two halves
void profile_sp_moved(Sim& s, uint16_t sp);  // the shadow call stack and the low-water mark
inline void profile_step(Sim& s) {  // once per instruction: keep it cheap
  const uint16_t sp = s.avr->data[0x5D] | (s.avr->data[0x5E] << 8);
  if (sp != g_last_sp) {
    // A push above the low-water mark, or a pop inside the open call: nothing else to see.
    if (!g_sp_half_steps && sp + 1 == g_last_sp && sp >= g_min_sp) g_last_sp = sp;
    else if (!g_sp_half_steps && sp == g_last_sp + 1 && sp <= g_shadow_top_sp) g_last_sp = sp;
    else profile_sp_moved(s, sp);
  }
  g_last_pc = s.avr->pc;
  if (g_probe_count) profile_probes(s);
}
void profile_report(Sim& s);
uint16_t profile_min_sp();
void profile_reset_sp();
uint32_t profile_min_sp_pc();  // the PC (byte address) when the deepest stack was reached
// The calls open then, innermost first: each one's return address (bytes) and SP after it.
int profile_min_sp_chain(Sim& s, uint32_t* ret, uint16_t* frame_sp, int cap);

void log_line(const char* fmt, ...) __attribute__((format(printf, 1, 2)));  // stderr, prefixed

}  // namespace vr

namespace vr {
// options.cpp: 0 to run, 1 to exit 0 (--help), 2 on a usage error
int parse_args(int argc, char** argv, Options& o);
bool check_elf(const char* path, char* err, int errlen);
// main.cpp
void request_reset(const char* cause);
void request_quit();
void stats_json(char* out, int len);
// timers.cpp
void timers_setup(Sim& s, bool exact);
void timers_tick(Sim& s);
void timers_after_reset();
// pins.cpp
bool pins_load_arm(const char* path, char* err, int errlen);
void pins_after_reset();
void pins_report();
}  // namespace vr
