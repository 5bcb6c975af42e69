// Clearing one stored sequence a step at a time: the log is compacted while the kernel loop
// keeps running (each step writes at most one EEPROM byte, and only when no write is pending).
#pragma once

#include <stdint.h>

namespace redarm {
namespace seq {

// Starts clearing sequence `s` (< kSequences); one clear at a time (false when one runs).
bool clear_begin(uint8_t s);
// One bounded step: a few entries read, at most one byte written. True when the clear is done.
bool clear_step();
bool clearing();

}  // namespace seq
}  // namespace redarm
