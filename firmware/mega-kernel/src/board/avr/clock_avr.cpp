// Board time from the Arduino core's Timer0 (micros() has 4 us resolution at 16 MHz).
#include <Arduino.h>

#include "board/clock.h"

namespace redarm {
namespace board {

uint32_t micros_now() { return micros(); }
uint32_t millis_now() { return millis(); }

}  // namespace board
}  // namespace redarm
