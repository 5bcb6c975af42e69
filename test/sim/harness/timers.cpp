// Dormant timers: Arduino's init() starts Timers 2-5 for analogWrite; with no interrupt enabled
// and no output connected nothing observes them, yet simavr would spend over half its time
// on their compare and overflow events. We park them until the firmware wakes one up.
#include <string.h>

#include <avr_timer.h>

#include "sim.h"

namespace vr {

struct TimerRegs {
  char name;
  uint16_t tccra, tccrb, timsk;
  uint8_t com_mask;  // the COMnx bits of TCCRnA
  bool parked;
  avr_timer_t* timer;
};
static TimerRegs g_timers[] = {
    {'2', 0xB0, 0xB1, 0x70, 0xF0, false, nullptr},
    {'3', 0x90, 0x91, 0x71, 0xFC, false, nullptr},
    {'4', 0xA0, 0xA1, 0x72, 0xFC, false, nullptr},
    {'5', 0x120, 0x121, 0x73, 0xFC, false, nullptr},
};
static bool g_exact = false;
static uint64_t g_parks = 0;

void timers_setup(Sim& s, bool exact) {
  g_exact = exact;
  for (avr_io_t* io = s.avr->io_port; io; io = io->next) {
    if (!io->kind || strcmp(io->kind, "timer") != 0) continue;
    avr_timer_t* t = (avr_timer_t*)io;
    for (auto& r : g_timers)
      if (r.name == t->name) r.timer = t;
  }
}

static void cancel_all(avr_t* avr, avr_timer_t* t) {
  avr_cycle_timer_t fns[8];
  int n = 0;
  for (avr_cycle_timer_slot_p s = avr->cycle_timers.timer; s && n < 8; s = s->next)
    if (s->param == t) {
      bool seen = false;
      for (int i = 0; i < n; i++) seen = seen || fns[i] == s->timer;
      if (!seen) fns[n++] = s->timer;
    }
  for (int i = 0; i < n; i++) avr_cycle_timer_cancel(avr, fns[i], t);
  if (n) g_parks++;
}

// Every host service (1 ms simulated).
void timers_tick(Sim& s) {
  if (g_exact) return;
  avr_t* avr = s.avr;
  for (auto& r : g_timers) {
    if (!r.timer) continue;
    bool dormant = avr->data[r.timsk] == 0 && (avr->data[r.tccra] & r.com_mask) == 0;
    if (dormant) {
      cancel_all(avr, r.timer);  // also whatever a register write has rescheduled since
      r.parked = true;
    } else if (r.parked) {
      // woken (an interrupt enabled or an output connected): clock off then back on through
      // simavr's own TCCRnB handler, which restarts the timer from its registers (TCNT
      // restarts at the current position, as it would have reached it anyway)
      r.parked = false;
      uint16_t io = AVR_DATA_TO_IO(r.tccrb);
      uint8_t v = avr->data[r.tccrb];
      if (avr->io[io].w.c && (v & 0x07)) {
        avr->io[io].w.c(avr, r.tccrb, v & ~0x07, avr->io[io].w.param);
        avr->io[io].w.c(avr, r.tccrb, v, avr->io[io].w.param);
      }
      trace_event("timer", "\"timer\":%c,\"parked\":false", r.name);
    }
  }
}

void timers_after_reset() {
  for (auto& r : g_timers) r.parked = false;
}

}  // namespace vr
