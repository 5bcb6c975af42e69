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
// A shadow call stack, for where the deepest stack was reached: a step that jumps away with
// SP 3 or more lower pushed a return address (a call or an interrupt; gcc's "rcall .+0",
// which only makes room, falls through to the next word); SP above a frame pops it.
struct ShadowFrame {
  uint16_t sp;
  uint32_t ret;  // byte address
};
constexpr int kShadowDepth = 64;
static ShadowFrame g_shadow[kShadowDepth];
static int g_shadow_depth = 0;
uint16_t g_last_sp = 0;
uint32_t g_last_pc = 0;
uint8_t g_sp_half_steps = 0;
uint16_t g_shadow_top_sp = 0xFFFF;
static uint32_t g_min_sp_pc = 0;
static ShadowFrame g_min_chain[kShadowDepth];
static int g_min_chain_len = 0;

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
void profile_reset_sp() {
  g_min_sp = 0xFFFF;
  g_min_sp_pc = 0;
  g_min_chain_len = 0;
}

// A flash word (byte address) of the firmware.
static uint16_t flash_word(avr_t* avr, uint32_t a) {
  return a + 1 <= avr->flashend ? (uint16_t)(avr->flash[a] | (avr->flash[a + 1] << 8)) : 0;
}
static bool out_to_sp(uint16_t op) {  // out 0x3D (SPL) or 0x3E (SPH), any register
  const uint16_t m = op & 0xFE0F;
  return m == 0xBE0D || m == 0xBE0E;
}
static bool out_to_sreg(uint16_t op) { return (op & 0xFE0F) == 0xBE0F; }

void profile_sp_moved(Sim& s, uint16_t now_sp) {
  avr_t* avr = s.avr;
  const uint32_t pc = avr->pc;
  // SP is two I/O bytes: gcc moves it by `out SPH`, `out SREG` (interrupts back on after one
  // more instruction), `out SPL`. Between the two halves SP is neither value (up to 255 bytes
  // off, which the low-water mark used to take as real): wait for the second half.
  // (A first half moves SP by whole pages: only then, or in between, is the code read.)
  uint8_t& half_steps = g_sp_half_steps;  // steps since the first half, the second to come
  if (half_steps) {
    if (!out_to_sp(flash_word(avr, g_last_pc)) && ++half_steps <= 3) return;
    half_steps = 0;  // whole again (or not gcc's sequence after all)
  } else if (((now_sp ^ g_last_sp) & 0xFF) == 0 && out_to_sp(flash_word(avr, g_last_pc))) {
    const uint16_t next = flash_word(avr, pc);
    if (out_to_sp(next) || (out_to_sreg(next) && out_to_sp(flash_word(avr, pc + 2)))) {
      half_steps = 1;
      return;
    }
  }
  if (now_sp + 3 <= g_last_sp && pc != g_last_pc + 2 && pc != g_last_pc + 4) {
    const uint8_t* st = avr->data + now_sp;  // high byte at the lowest address
    const uint32_t ret = (((uint32_t)st[1] << 16) | (st[2] << 8) | st[3]) * 2;
    if (g_shadow_depth < kShadowDepth) g_shadow[g_shadow_depth++] = {now_sp, ret};
  }
  while (g_shadow_depth && now_sp > g_shadow[g_shadow_depth - 1].sp) --g_shadow_depth;
  g_shadow_top_sp = g_shadow_depth ? g_shadow[g_shadow_depth - 1].sp : 0xFFFF;
  g_last_sp = now_sp;
  if (now_sp < g_min_sp && now_sp > 0x200) {
    g_min_sp = now_sp;
    g_min_sp_pc = pc;
    g_min_chain_len = g_shadow_depth;
    for (int i = 0; i < g_shadow_depth; ++i) g_min_chain[i] = g_shadow[g_shadow_depth - 1 - i];
  }
}

uint32_t profile_min_sp_pc() { return g_min_sp_pc; }

int profile_min_sp_chain(Sim& s, uint32_t* ret, uint16_t* frame_sp, int cap) {
  const int n = g_min_chain_len < cap ? g_min_chain_len : cap;
  for (int i = 0; i < n; ++i) {
    ret[i] = g_min_chain[i].ret;
    frame_sp[i] = g_min_chain[i].sp;
  }
  return n;
}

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
