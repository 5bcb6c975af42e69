// Cycle counts of chosen firmware functions (entry PC to return) and the stack's low-water mark.
#include <stdlib.h>
#include <string.h>

#include "sim.h"

namespace vr {

struct Probe {
  char name[64];
  uint32_t addr;  // byte address of the function's first instruction
  bool active;
  uint16_t entry_sp;
  uint32_t ret_addr;
  uint64_t start;
  uint64_t count, total, min, max;
};
static Probe g_probes[16];
int g_probe_count = 0;
uint16_t g_min_sp = 0xFFFF;

static inline uint16_t sp(avr_t* avr) { return avr->data[0x5D] | (avr->data[0x5E] << 8); }

bool profile_setup(Sim& s, const char* spec, char* err, int errlen) {
  if (!spec) return true;
  char buf[1024];
  snprintf(buf, sizeof(buf), "%s", spec);
  for (char* tok = strtok(buf, ","); tok; tok = strtok(nullptr, ",")) {
    char* eq = strchr(tok, '=');
    if (!eq || g_probe_count >= 16) {
      snprintf(err, errlen, "--profile wants NAME=ADDR[,NAME=ADDR...] (16 at most), got '%s'", tok);
      return false;
    }
    *eq = 0;
    Probe& p = g_probes[g_probe_count++];
    memset(&p, 0, sizeof(p));
    snprintf(p.name, sizeof(p.name), "%s", tok);
    p.addr = (uint32_t)strtoul(eq + 1, nullptr, 0);
  }
  return true;
}

void profile_probes(Sim& s) {
  avr_t* avr = s.avr;
  uint16_t now_sp = sp(avr);
  for (int i = 0; i < g_probe_count; i++) {
    Probe& p = g_probes[i];
    if (!p.active) {
      if (avr->pc != p.addr) continue;
      // the 3-byte return address the CALL pushed, high byte at the lowest address
      const uint8_t* st = avr->data + now_sp;
      p.ret_addr = ((st[1] << 16) | (st[2] << 8) | st[3]) * 2;
      p.entry_sp = now_sp;
      p.start = avr->cycle;
      p.active = true;
    } else if (avr->pc == p.ret_addr && now_sp >= p.entry_sp + 3) {
      uint64_t c = avr->cycle - p.start;
      p.active = false;
      p.count++;
      p.total += c;
      if (p.count == 1 || c < p.min) p.min = c;
      if (c > p.max) p.max = c;
      trace_event("profile", "\"name\":\"%s\",\"cycles\":%llu", p.name, (unsigned long long)c);
    }
  }
}

uint16_t profile_min_sp() { return g_min_sp; }
void profile_reset_sp() { g_min_sp = 0xFFFF; }

void profile_report(Sim& s) {
  for (int i = 0; i < g_probe_count; i++) {
    Probe& p = g_probes[i];
    if (p.count)
      log_line("profile %s: %llu calls, cycles min %llu mean %.0f max %llu", p.name,
               (unsigned long long)p.count, (unsigned long long)p.min, (double)p.total / p.count,
               (unsigned long long)p.max);
    else
      log_line("profile %s: never called", p.name);
  }
}

}  // namespace vr
