// Board seam: the status LEDs (motors D22, Wi-Fi D23, fault D24, heartbeat D13).
#pragma once

#include <stdint.h>

namespace redarm {
namespace board {

enum Led : uint8_t { kLedMotors = 0, kLedWifi = 1, kLedFault = 2, kLedHeartbeat = 3 };
constexpr uint8_t kLedCount = 4;

void leds_begin();
void led_set(Led led, bool on);
bool led_get(Led led);

}  // namespace board
}  // namespace redarm
