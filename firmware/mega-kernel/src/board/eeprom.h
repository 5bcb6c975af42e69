// Board seam: the 4 KB EEPROM. Writes skip unchanged bytes (each write takes ~3.4 ms).
#pragma once

#include <stdint.h>

namespace redarm {
namespace board {

constexpr uint16_t kEepromSize = 4096;

void eeprom_read(uint16_t addr, void* out, uint16_t n);
void eeprom_update(uint16_t addr, const void* data, uint16_t n);
// No write in progress: a one-byte update started now returns at once (the hardware finishes
// it in the background) instead of waiting ~3.4 ms for the previous one.
bool eeprom_ready();

}  // namespace board
}  // namespace redarm
