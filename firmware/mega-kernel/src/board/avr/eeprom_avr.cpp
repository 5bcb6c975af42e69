// The ATmega2560's EEPROM through avr-libc; long updates keep the watchdog fed.
#include <avr/eeprom.h>

#include "board/eeprom.h"
#include "board/system.h"

namespace redarm {
namespace board {

void eeprom_read(uint16_t addr, void* out, uint16_t n) {
  if (addr >= kEepromSize) return;
  if (n > kEepromSize - addr) n = kEepromSize - addr;
  eeprom_read_block(out, (const void*)addr, n);
}

bool eeprom_ready() { return eeprom_is_ready(); }

void eeprom_update(uint16_t addr, const void* data, uint16_t n) {
  const uint8_t* p = (const uint8_t*)data;
  for (uint16_t i = 0; i < n && (uint32_t)addr + i < kEepromSize; ++i) {
    eeprom_update_byte((uint8_t*)(addr + i), p[i]);  // ~3.4 ms when the byte changes
    if ((i & 31) == 31) watchdog_kick();
  }
}

}  // namespace board
}  // namespace redarm
