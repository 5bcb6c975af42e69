// UART1 wired to the HerkuleX servo models: bytes in and out with timestamps, joint trace,
// and the fault-injection commands.
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "servo_stub.h"
#include "sim.h"

namespace vr {

static StubServoBus* g_bus = nullptr;
static double g_reported[8];
static bool g_have_report = false;
static uint64_t g_next_joint_cycle = 0;
static uint64_t g_last_joint_emit = 0;
static constexpr uint64_t kJointPeriod = kCpuHz / 100;  // sampled at 100 Hz, emitted on change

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
  g_bus = new StubServoBus(list, n);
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
  g_next_joint_cycle = s.avr->cycle + kJointPeriod;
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
  char what[32] = "", argtext[32] = "";
  int id = -1;
  if (sscanf(cmd, "servo %d %31s %31s", &id, what, argtext) < 2) {
    snprintf(msg, msglen, "want: servo ID silent|corrupt RATE|overload|overheat|push DEG|clear");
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
  if (!strcmp(what, "silent")) arg = strcmp(argtext, "off") == 0 ? 0 : 1;
  else if (!strcmp(what, "corrupt")) arg = argtext[0] ? atof(argtext) : 1.0;
  else if (!strcmp(what, "push")) arg = atof(argtext);
  if (!strcmp(what, "corrupt") && (arg < 0 || arg > 1)) {
    snprintf(msg, msglen, "corrupt RATE is a fraction 0..1");
    return false;
  }
  if (!g_bus->inject(index, what, arg, msg, msglen)) {
    snprintf(msg, msglen, "unknown fault '%s' (silent, corrupt, overload, overheat, push, clear)",
             what);
    return false;
  }
  trace_event("fault", "\"servo\":%d,\"what\":\"%s\",\"arg\":%g", id, what, arg);
  log_line("t=%.4f s: fault injected: servo %d %s %g", s.t_s(), id, what, arg);
  snprintf(msg, msglen, "servo %d %s %g", id, what, arg);
  return true;
}

}  // namespace vr
