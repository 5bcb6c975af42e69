// UART1 wired to the HerkuleX servo models: bytes in and out with timestamps, joint trace,
// and the fault-injection commands.
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "sim.h"

#if VR_HAVE_HERKULEX_MODEL
#include "herkulex_model.h"
#include <string>
#include <vector>
#else
#include "servo_stub.h"
#endif

namespace vr {

#if VR_HAVE_HERKULEX_MODEL
// The herkulex area's DRS-0101 models: bytes are handed over when complete on the wire.
class ModelBus {
 public:
  ModelBus(const uint8_t* ids, int n) : bus_(std::vector<uint8_t>(ids, ids + n)) {}
  void receive(uint8_t b, double t_s) { bus_.on_mcu_byte(b, t_s + bus_.byte_time_s()); }
  int take_reply(double t_s, uint8_t* out, int max) {
    // a byte whose start bit is due now enters the UART pacer, which spaces the frames
    return bus_.take_reply(t_s + bus_.byte_time_s(), out, max);
  }
  void advance(double t_s) { bus_.advance(t_s); }
  int count() const { return bus_.count(); }
  uint8_t id(int i) const { return bus_.id(i); }
  double angle_deg(int i) const { return bus_.angle_deg(i); }
  bool inject(int i, const char* what, double arg, char* msg, int len) {
    return bus_.inject(i, what, arg, g_sim.t_s(), msg, len);
  }
  bool spec(const char* text, char* msg, int len) {
    std::string err;
    if (bus_.apply_fault(text, g_sim.t_s(), &err)) return true;
    snprintf(msg, len, "%s", err.c_str());
    return false;
  }
  static const char* name() { return "herkulex_model"; }

 private:
  hxmodel::BusModel bus_;
};
#else
class ModelBus : public StubServoBus {
 public:
  using StubServoBus::StubServoBus;
  bool spec(const char*, char* msg, int len) {
    snprintf(msg, len, "fault specs need the herkulex models (test/sim/models/)");
    return false;
  }
  static const char* name() { return "stub"; }
};
#endif

static ModelBus* g_bus = nullptr;
static double g_reported[8];
static bool g_have_report = false;
static uint64_t g_next_joint_cycle = 0;
static uint64_t g_last_joint_emit = 0;
static uint64_t g_joint_period = kCpuHz / 100;  // sampled at 100 Hz (--joint-hz), emitted on change

bool bus_setup(Sim& s, const char* ids, char* err, int errlen) {
  uint8_t list[8];
  int n = 0;
  const char* p = ids;
  while (*p && n < 8) {
    char* end;
    long v = strtol(p, &end, 0);
    if (end == p || v < 0 || v > 253) {
      snprintf(err, errlen, "bad servo id list '%s' (want e.g. 1,2,3,4; ids 0..253)", ids);
      return false;
    }
    list[n++] = (uint8_t)v;
    p = *end == ',' ? end + 1 : end;
    if (*end && *end != ',') {
      snprintf(err, errlen, "bad servo id list '%s'", ids);
      return false;
    }
  }
  if (n == 0) {
    snprintf(err, errlen, "empty servo id list");
    return false;
  }
  g_bus = new ModelBus(list, n);
  if (s.opt.joint_hz > 0) g_joint_period = (uint64_t)(kCpuHz / s.opt.joint_hz);
  if (s.opt.verbose) log_line("servo bus: %d servos (%s)", n, ModelBus::name());
  return true;
}

void bus_on_tx(Sim& s, uint8_t byte) { g_bus->receive(byte, s.t_s()); }

static void emit_joints(Sim& s) {
  char deg[256];
  int k = 0;
  deg[0] = 0;
  for (int i = 0; i < g_bus->count(); i++)
    k += snprintf(deg + k, sizeof(deg) - k, "%s%.3f", i ? "," : "", g_bus->angle_deg(i));
  char ids[64];
  int m = 0;
  for (int i = 0; i < g_bus->count(); i++)
    m += snprintf(ids + m, sizeof(ids) - m, "%s%u", i ? "," : "", g_bus->id(i));
  trace_event("joints", "\"deg\":[%s],\"ids\":[%s]", deg, ids);
}

void bus_tick(Sim& s) {
  double t = s.t_s();
  g_bus->advance(t);
  uint8_t out[64];
  int n;
  while ((n = g_bus->take_reply(t, out, sizeof(out))) > 0) uart_push_from_model(s.bus, out, n);
  if (s.avr->cycle < g_next_joint_cycle) return;
  g_next_joint_cycle = s.avr->cycle + g_joint_period;
  bool changed = !g_have_report;
  for (int i = 0; i < g_bus->count(); i++)
    if (fabs(g_bus->angle_deg(i) - g_reported[i]) > 1e-6) changed = true;
  // on change, and once a second anyway so a reader joining late learns where the arm is
  if (!changed && s.avr->cycle - g_last_joint_emit < kCpuHz) return;
  for (int i = 0; i < g_bus->count(); i++) g_reported[i] = g_bus->angle_deg(i);
  g_have_report = true;
  g_last_joint_emit = s.avr->cycle;
  emit_joints(s);
}

void bus_after_reset(Sim& s) { g_next_joint_cycle = s.avr->cycle; }

bool bus_command(Sim& s, const char* cmd, char* msg, int msglen) {
  if (!strncmp(cmd, "fault ", 6)) {  // the model's own spec grammar (docs/herkulex.md)
    if (!g_bus->spec(cmd + 6, msg, msglen)) return false;
    trace_event("fault", "\"spec\":\"%s\"", cmd + 6);
    log_line("t=%.4f s: fault injected: %s", s.t_s(), cmd + 6);
    snprintf(msg, msglen, "%s", cmd + 6);
    return true;
  }
  char what[32] = "", argtext[32] = "";
  int id = -1;
  if (sscanf(cmd, "servo %d %31s %31s", &id, what, argtext) < 2) {
    snprintf(msg, msglen, "want: servo ID silent|corrupt RATE|overload|overheat|push DEG|clear ..., "
             "or fault SPEC");
    return false;
  }
  int index = -1;
  for (int i = 0; i < g_bus->count(); i++)
    if (g_bus->id(i) == id) index = i;
  if (index < 0) {
    snprintf(msg, msglen, "no servo with id %d on the bus", id);
    return false;
  }
  double arg = 1;
  if (!strcmp(what, "silent") || !strcmp(what, "disconnect"))
    arg = strcmp(argtext, "off") == 0 ? 0 : 1;
  else if (!strcmp(what, "corrupt")) arg = argtext[0] ? atof(argtext) : 1.0;
  else if (!strcmp(what, "push") || !strcmp(what, "junk")) arg = strtod(argtext, nullptr);
  if (!strcmp(what, "corrupt") && (arg < 0 || arg > 1)) {
    snprintf(msg, msglen, "corrupt RATE is a fraction 0..1");
    return false;
  }
  if (!g_bus->inject(index, what, arg, msg, msglen)) {
    snprintf(msg, msglen, "unknown fault '%s' (silent, corrupt, overload, overheat, voltage, driver, "
             "push, disconnect, junk, clear)",
             what);
    return false;
  }
  trace_event("fault", "\"servo\":%d,\"what\":\"%s\",\"arg\":%g", id, what, arg);
  log_line("t=%.4f s: fault injected: servo %d %s %g", s.t_s(), id, what, arg);
  snprintf(msg, msglen, "servo %d %s %g", id, what, arg);
  return true;
}

}  // namespace vr
