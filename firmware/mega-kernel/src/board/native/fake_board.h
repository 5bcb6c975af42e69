// Test hooks of the native board: inject received bytes, read what was sent, move time,
// look at the EEPROM, PWM and LEDs. Only the native tests include this.
#pragma once

#include <stdint.h>

#include "board/leds.h"
#include "board/pwm.h"
#include "board/serial.h"

namespace redarm {
namespace fake {

void reset_all();  // power-on state: empty rings, time 0, EEPROM erased (0xFF)

// Received bytes, as the ISR would see them (real-time bytes of command ports become flags).
// Returns how many fitted in the 256-byte ring; the rest are lost (a kLostByte marks where).
uint16_t inject(board::Port port, const char* bytes, uint16_t n);
uint16_t inject(board::Port port, const char* text);
// Everything written to a port since the last take (NUL-terminated, at most 64 KB kept).
const char* tx(board::Port port);
uint32_t tx_len(board::Port port);
void tx_clear(board::Port port);
// Bytes written to a port, consumed by the caller (for a fake servo on the bus).
int16_t tx_pop(board::Port port);

void set_micros(uint32_t us);
void advance_us(uint32_t us);

uint8_t* eeprom();
uint32_t eeprom_writes();             // changed bytes written since reset_all()
uint32_t eeprom_writes_while_busy();  // of those, written while eeprom_ready() was false
void set_eeprom_ready(bool ready);    // what eeprom_ready() answers (true after reset_all())
// Model the chip's byte write time (0 = instant, the default): a write while one is in
// progress moves the clock to its end, as the AVR's busy wait would.
void set_eeprom_write_us(uint32_t us);
bool led(board::Led l);
uint16_t pwm_us(board::PwmChannel ch);
bool watchdog_running();

}  // namespace fake
}  // namespace redarm
