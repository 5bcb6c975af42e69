// redarm-sim: the kernel's ELF on a simulated ATmega2560 at 16 MHz, with ptys, servos and a trace.
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <avr_eeprom.h>
#include <sim_elf.h>
#include <sim_gdb.h>

#include "sim.h"

namespace vr {

Sim g_sim;
static volatile sig_atomic_t g_quit = 0;
static void (*g_core_reset)(avr_t*) = nullptr;
static avr_run_t g_normal_run = nullptr;
static void (*g_core_sleep)(avr_t*, avr_cycle_count_t) = nullptr;
static double g_wall0 = 0;

static double wall_s() {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + ts.tv_nsec * 1e-9;
}

static double cpu_s() {
  struct timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + ts.tv_nsec * 1e-9;
}

void log_line(const char* fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  fprintf(stderr, "redarm-sim: ");
  vfprintf(stderr, fmt, ap);
  fprintf(stderr, "\n");
  va_end(ap);
}

void request_reset(const char* cause) { g_sim.pending_reset_cause = cause; }
void request_quit() { g_quit = 1; }

void stats_json(char* out, int len) {
  double wall = wall_s() - g_wall0, sim = g_sim.t_s(), cpu = cpu_s();
  uint32_t ret[12];
  uint16_t frame_sp[12];
  const int nret = profile_min_sp_chain(g_sim, ret, frame_sp, 12);
  char chain[12 * 16 + 1] = "";
  for (int i = 0; i < nret; ++i) {
    const size_t at = strlen(chain);
    snprintf(chain + at, sizeof(chain) - at, "%s[%u,%u]", i ? "," : "", ret[i], frame_sp[i]);
  }
  snprintf(out, len,
           "{\"ok\":true,\"t_s\":%.7f,\"cycles\":%llu,\"wall_s\":%.3f,\"speed\":%.3f,"
           "\"cpu_s\":%.3f,\"speed_cpu\":%.3f,"
           "\"idle_fraction\":%.4f,\"resets\":%llu,\"min_sp\":%u,\"usb_rx\":%llu,\"usb_tx\":%llu,"
           "\"wifi_rx\":%llu,\"wifi_tx\":%llu,\"bus_rx\":%llu,\"bus_tx\":%llu,\"state\":%d,"
           "\"usb_tx_dropped\":%llu,\"wifi_tx_dropped\":%llu,\"min_sp_pc\":%u,"
           "\"min_sp_chain\":[%s]}",
           sim, (unsigned long long)g_sim.avr->cycle, wall, wall > 0 ? sim / wall : 0, cpu,
           cpu > 0 ? sim / cpu : 0,
           g_sim.avr->cycle ? (double)g_sim.idle_cycles / g_sim.avr->cycle : 0,
           (unsigned long long)g_sim.resets, profile_min_sp(),
           (unsigned long long)g_sim.usb.rx_bytes, (unsigned long long)g_sim.usb.tx_bytes,
           (unsigned long long)g_sim.wifi.rx_bytes, (unsigned long long)g_sim.wifi.tx_bytes,
           (unsigned long long)g_sim.bus.rx_bytes, (unsigned long long)g_sim.bus.tx_bytes,
           g_sim.avr->state, (unsigned long long)g_sim.usb.tx_dropped,
           (unsigned long long)g_sim.wifi.tx_dropped, profile_min_sp_pc(), chain);
}

static void on_reset(avr_t* avr) {
  if (g_core_reset) g_core_reset(avr);
  const char* cause = g_sim.pending_reset_cause;
  if (!cause) cause = (g_normal_run && avr->run != g_normal_run) ? "watchdog" : "reset";
  g_sim.pending_reset_cause = nullptr;
  g_sim.resets++;
  trace_event("reset", "\"cause\":\"%s\"", cause);
  log_line("t=%.4f s: MCU reset (%s)", g_sim.t_s(), cause);
  uart_after_reset(g_sim, g_sim.usb);
  uart_after_reset(g_sim, g_sim.bus);
  uart_after_reset(g_sim, g_sim.wifi);
  bus_after_reset(g_sim);
  pins_after_reset();
  timers_after_reset();
}

static void on_sleep(avr_t* avr, avr_cycle_count_t how_long) {
  g_sim.idle_cycles += how_long;  // time is paced in the main loop, not by sleeping here
  if (avr->gdb && g_core_sleep) g_core_sleep(avr, how_long);
}

static void on_signal(int) {
  g_quit = 1;
  if (g_sim.avr && g_sim.avr->gdb) {
    // simavr may be blocked in accept() waiting for gdb to come back (and sleeps 5 s when that
    // is interrupted): leave at once, cleaning up only with async-signal-safe calls
    if (g_sim.opt.control) unlink(g_sim.opt.control);
    _exit(0);
  }
}

static bool eeprom_io(avr_t* avr, bool save) {
  if (!g_sim.opt.eeprom) return true;
  static uint8_t image[4096];
  avr_eeprom_desc_t d = {image, 0, sizeof(image)};
  if (save) {
    avr_ioctl(avr, AVR_IOCTL_EEPROM_GET, &d);
    FILE* f = fopen(g_sim.opt.eeprom, "wb");
    if (!f) return false;
    fwrite(d.ee, 1, sizeof(image), f);
    fclose(f);
    return true;
  }
  FILE* f = fopen(g_sim.opt.eeprom, "rb");
  if (!f) return true;  // first run: the EEPROM starts erased
  size_t n = fread(image, 1, sizeof(image), f);
  fclose(f);
  d.size = (uint32_t)n;
  avr_ioctl(avr, AVR_IOCTL_EEPROM_SET, &d);
  return true;
}

static void make_link(const char* link, const char* target) {
  if (!link) return;
  unlink(link);
  if (symlink(target, link) != 0) log_line("cannot link %s -> %s: %s", link, target, strerror(errno));
}

// After a crash or a sleep with interrupts off the real chip is dead until reset; we report it,
// then reset (or stay halted with --halt-stays, still answering the control socket).
static void handle_halt(Sim& s, bool* reported) {
  avr_t* avr = s.avr;
  if (!*reported) {
    bool crashed = avr->state == cpu_Crashed;
    bool wdt = avr->data[0x60] & 0x08;  // WDTCSR.WDE: the watchdog would reset the chip
    const char* what = crashed ? "crash" : "halt";
    // simavr prints the precise cause just before (bad opcode, jump outside flash, access
    // outside RAM); a real chip would run on into garbage, which is no better
    const char* why = crashed ? "simavr stopped the core: invalid opcode, PC or RAM access"
                              : "sleep with interrupts disabled";
    trace_event(what, "\"pc\":%u,\"reason\":\"%s\"", avr->pc, why);
    log_line("t=%.4f s: firmware %s at pc 0x%05x: %s", s.t_s(), what, avr->pc, why);
    *reported = true;
    if (wdt) request_reset("watchdog");
    else if (!s.opt.halt_stays) request_reset(crashed ? "after_crash" : "after_halt");
  }
}

static void host_service(Sim& s, double* ref_wall, double* ref_sim) {
  uart_host_io(s, s.usb);
  uart_host_io(s, s.wifi);
  control_host_io(s);
  trace_poll();
  trace_flush();
  pins_tick(s);
  timers_tick(s);
  if (s.opt.fast) return;
  double ahead = (*ref_wall + (s.t_s() - *ref_sim)) - wall_s();
  if (ahead > 0) {
    struct pollfd fds[2] = {{s.usb.master_fd, POLLIN, 0}, {s.wifi.master_fd, POLLIN, 0}};
    struct timespec ts = {(time_t)ahead, (long)((ahead - (time_t)ahead) * 1e9)};
    ppoll(fds, 2, &ts, nullptr);  // input wakes us early; its bytes still wait for their slot
  } else if (ahead < -0.2) {
    *ref_wall = wall_s();  // too slow to keep up: resynchronise rather than race to catch up
    *ref_sim = s.t_s();
  }
}

static int run(Sim& s) {
  avr_t* avr = s.avr;
  const uint64_t kTick = 128;             // 8 us: UART slots, servo models, timed commands
  const uint64_t kHost = kCpuHz / 1000;   // 1 ms: host I/O, trace flush, wall-clock pacing
  uint64_t next_tick = avr->cycle, next_host = avr->cycle + kHost;
  double ref_wall = wall_s(), ref_sim = s.t_s();
  bool halt_reported = false;
  uint32_t ticks = 0;
  uint64_t stop_cycle = s.opt.stop_after_s > 0 ? (uint64_t)(s.opt.stop_after_s * kCpuHz) : 0;
  while (!g_quit) {
    if (s.pending_reset_cause) {
      avr_reset(avr);
      halt_reported = false;
    }
    int st = avr->state;
    if (st == cpu_Crashed || st == cpu_Done) {
      handle_halt(s, &halt_reported);
      if (s.pending_reset_cause) continue;
      host_service(s, &ref_wall, &ref_sim);
      usleep(10000);
      ref_wall = wall_s();
      ref_sim = s.t_s();
      continue;
    }
    if (st == cpu_Stopped) {  // halted by gdb: let it talk, keep the wall clock out of it
      avr_run(avr);
      ref_wall = wall_s();
      ref_sim = s.t_s();
      continue;
    }
    avr_run(avr);
    profile_step(s);
    if (avr->pc == 0 && avr->state == cpu_Running && avr->cycle > 16 && !s.pending_reset_cause) {
      // execution reached the reset vector without a reset: a null call or a deliberate jmp 0
      trace_event("crash", "\"pc\":0,\"reason\":\"jump to the reset vector\"");
      log_line("t=%.4f s: firmware jumped to address 0 (not a real reset)", s.t_s());
      request_reset("jump_to_0");
    }
    if (avr->cycle >= next_tick) {
      next_tick = avr->cycle + kTick;
      uart_tick(s, s.usb);
      uart_tick(s, s.wifi);
      if ((++ticks & 3) == 0) bus_tick(s);  // 32 us: well inside a bus frame (85 us)
      uart_tick(s, s.bus);
      control_tick(s);
    }
    if (avr->cycle >= next_host) {
      next_host = avr->cycle + kHost;
      host_service(s, &ref_wall, &ref_sim);
      if (stop_cycle && avr->cycle >= stop_cycle) break;
    }
  }
  return 0;
}

}  // namespace vr

using namespace vr;

int main(int argc, char** argv) {
  Sim& s = g_sim;
  int rc = parse_args(argc, argv, s.opt);
  if (rc) return rc == 1 ? 0 : rc;
  char err[400];
  if (!check_elf(s.opt.elf, err, sizeof(err))) {
    fprintf(stderr, "redarm-sim: %s\n", err);
    return 2;
  }
  elf_firmware_t fw;
  memset(&fw, 0, sizeof(fw));
  // libsimavr reports what it loaded on stdout, where our first line must be the JSON
  fflush(stdout);
  int saved_stdout = dup(1);
  int devnull = open("/dev/null", O_WRONLY);
  dup2(devnull, 1);
  int loaded = elf_read_firmware(s.opt.elf, &fw);
  fflush(stdout);
  dup2(saved_stdout, 1);
  close(devnull);
  close(saved_stdout);
  if (loaded != 0 || fw.flashsize == 0) {
    fprintf(stderr, "redarm-sim: %s: cannot load (no code in it?)\n", s.opt.elf);
    return 2;
  }
  if (fw.mmcu[0] && strcmp(fw.mmcu, "atmega2560") != 0) {
    fprintf(stderr, "redarm-sim: %s: built for %s, not atmega2560\n", s.opt.elf, fw.mmcu);
    return 2;
  }
  if (fw.flashsize > 256 * 1024) {
    fprintf(stderr, "redarm-sim: %s: %u bytes of code do not fit the ATmega2560\n", s.opt.elf,
            fw.flashsize);
    return 2;
  }
  s.avr = avr_make_mcu_by_name("atmega2560");
  if (!s.avr) {
    fprintf(stderr, "redarm-sim: this libsimavr has no atmega2560 core\n");
    return 2;
  }
  avr_init(s.avr);
  s.avr->log = s.opt.verbose ? LOG_TRACE : LOG_ERROR;
  fw.frequency = kCpuHz;
  avr_load_firmware(s.avr, &fw);
  s.avr->frequency = kCpuHz;
  g_core_reset = s.avr->reset;
  s.avr->reset = on_reset;
  g_normal_run = s.avr->run;
  g_core_sleep = s.avr->sleep;
  s.avr->sleep = on_sleep;

  s.usb = UartPort();
  s.usb.name = '0'; s.usb.label = "usb"; s.usb.reg_base = 0xC0;
  s.bus.name = '1'; s.bus.label = "bus"; s.bus.reg_base = 0xC8;
  s.wifi.name = '2'; s.wifi.label = "wifi"; s.wifi.reg_base = 0xD0;
  if (!trace_open(s.opt.trace, err, sizeof(err)) || !uart_setup(s, s.usb, true, err, sizeof(err)) ||
      !uart_setup(s, s.wifi, true, err, sizeof(err)) || !uart_setup(s, s.bus, false, err, sizeof(err)) ||
      !bus_setup(s, s.opt.servo_ids, err, sizeof(err)) || !control_setup(s, err, sizeof(err)) ||
      !profile_setup(s, s.opt.profile, err, sizeof(err)) ||
      (s.opt.arm && !pins_load_arm(s.opt.arm, err, sizeof(err)))) {
    fprintf(stderr, "redarm-sim: %s\n", err);
    return 2;
  }
  pins_setup(s);
  timers_setup(s, s.opt.exact_timers);
  eeprom_io(s.avr, false);
  make_link(s.opt.link_usb, s.usb.pty_path);
  make_link(s.opt.link_wifi, s.wifi.pty_path);
  signal(SIGPIPE, SIG_IGN);
  prctl(PR_SET_PDEATHSIG, SIGTERM);  // a launcher that dies takes its simulator with it
  // no SA_RESTART: a signal must break simavr's blocking accept() when gdb has detached
  struct sigaction sa;
  memset(&sa, 0, sizeof(sa));
  sa.sa_handler = on_signal;
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGHUP, &sa, nullptr);

  printf("{\"usb\":\"%s\",\"wifi\":\"%s\",\"trace\":%s%s%s,\"control\":%s%s%s,\"gdb\":%d,"
         "\"elf\":\"%s\",\"fast\":%s,\"pid\":%d}\n",
         s.usb.pty_path, s.wifi.pty_path, s.opt.trace ? "\"" : "", s.opt.trace ? s.opt.trace : "null",
         s.opt.trace ? "\"" : "", s.opt.control ? "\"" : "", s.opt.control ? s.opt.control : "null",
         s.opt.control ? "\"" : "", s.opt.gdb_port, s.opt.elf, s.opt.fast ? "true" : "false",
         (int)getpid());
  fflush(stdout);
  dup2(2, 1);  // the JSON line is the only thing on stdout; libsimavr's chatter goes to stderr
  if (s.opt.gdb_port) {
    s.avr->gdb_port = s.opt.gdb_port;
    if (s.opt.gdb_wait) s.avr->state = cpu_Stopped;
    avr_gdb_init(s.avr);
  }
  trace_event("boot", "\"elf\":\"%s\",\"fast\":%s", s.opt.elf, s.opt.fast ? "true" : "false");
  g_wall0 = wall_s();
  run(s);

  char stats[1000];
  stats_json(stats, sizeof(stats));
  trace_event("exit", "\"stats\":%s", stats);
  trace_close();
  eeprom_io(s.avr, true);
  double wall = wall_s() - g_wall0;
  double cpu = cpu_s();
  log_line("ran %.3f s simulated in %.3f s (%.2fx real time; %.2fx per CPU second), "
           "MCU asleep %.1f%%, %llu reset(s)",
           s.t_s(), wall, wall > 0 ? s.t_s() / wall : 0, cpu > 0 ? s.t_s() / cpu : 0,
           s.avr->cycle ? 100.0 * s.idle_cycles / s.avr->cycle : 0.0,
           (unsigned long long)s.resets);
  pins_report();
  profile_report(s);
  if (s.opt.control) unlink(s.opt.control);
  if (s.opt.trace && !strncmp(s.opt.trace, "unix:", 5)) unlink(s.opt.trace + 5);
  return 0;
}
