// Board seam: watchdog, reset cause, and the RAM/stack measures reported by M115/M122.
#pragma once

#include <stdint.h>

namespace redarm {
namespace board {

enum ResetCause : uint8_t { kResetPower = 0, kResetExternal, kResetBrownout, kResetWatchdog,
                            kResetUnknown };

ResetCause reset_cause();
const char* reset_cause_name(ResetCause c);
void watchdog_begin();  // about 1 s
void watchdog_kick();

// Bytes of the stack area never touched since boot (painted at start-up): the margin left.
uint16_t stack_never_used();
// Bytes between the heap top and the present stack pointer.
uint16_t ram_free_now();
// Static RAM (.data + .bss) in bytes.
uint16_t ram_static();

}  // namespace board
}  // namespace redarm
