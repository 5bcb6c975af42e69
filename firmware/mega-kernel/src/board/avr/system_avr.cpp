// Watchdog, reset cause and the stack-painting RAM measure on the ATmega2560.
#include <avr/io.h>
#include <avr/wdt.h>
#include <string.h>

#include "board/system.h"

extern uint8_t _end;     // end of .bss/.noinit: the heap would start here (we never malloc)
extern uint8_t __stack;  // RAMEND

namespace {
constexpr uint8_t kPaint = 0xC5;
uint8_t mcusr_at_boot __attribute__((section(".noinit")));
}  // namespace

// Runs before main (no stack frame, r1 not yet zero): paint _end..RAMEND, save and clear
// the reset flags, stop a watchdog left running by a watchdog reset.
extern "C" void redarm_early_init() __attribute__((naked, used, section(".init3")));
extern "C" void redarm_early_init() {
  asm volatile(
      "    ldi r30, lo8(_end)\n"
      "    ldi r31, hi8(_end)\n"
      "    ldi r24, 0xC5\n"  // kPaint
      "    ldi r25, hi8(__stack)\n"
      "    rjmp 2f\n"
      "1:  st Z+, r24\n"
      "2:  cpi r30, lo8(__stack)\n"
      "    cpc r31, r25\n"
      "    brlo 1b\n"
      :
      :
      : "r24", "r25", "r30", "r31", "memory");
  mcusr_at_boot = MCUSR;
  MCUSR = 0;
  wdt_disable();
}

namespace redarm {
namespace board {

ResetCause reset_cause() {
  if (mcusr_at_boot & (1 << WDRF)) return kResetWatchdog;
  if (mcusr_at_boot & (1 << BORF)) return kResetBrownout;
  if (mcusr_at_boot & (1 << EXTRF)) return kResetExternal;
  if (mcusr_at_boot & (1 << PORF)) return kResetPower;
  return kResetUnknown;
}

void watchdog_begin() { wdt_enable(WDTO_1S); }
void watchdog_kick() { wdt_reset(); }

uint16_t stack_never_used() {
  // Four bytes a step while they are all paint (a byte loop over 1.7 KB was 1.6 ms, which a
  // report sent during a line made a segment late by), then the last few one by one.
  constexpr uint32_t kPaint4 = 0x01010101ul * kPaint;
  const uint8_t* p = &_end;
  while (p + 4 <= &__stack) {
    uint32_t w;
    memcpy(&w, p, sizeof(w));
    if (w != kPaint4) break;
    p += 4;
  }
  while (p < &__stack && *p == kPaint) ++p;
  return (uint16_t)(p - &_end);
}

uint16_t ram_free_now() {
  uint8_t here;
  return (uint16_t)(&here - &_end);
}

uint16_t ram_static() { return (uint16_t)(&_end - (uint8_t*)RAMSTART); }

}  // namespace board
}  // namespace redarm
