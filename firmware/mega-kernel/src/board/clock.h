// Board seam: time since boot (wrapping 32-bit counters; compare with subtraction).
#pragma once

#include <stdint.h>

namespace redarm {
namespace board {

uint32_t micros_now();
uint32_t millis_now();

}  // namespace board
}  // namespace redarm
