// The LEDs: motors D22 (PA0), Wi-Fi D23 (PA1), fault D24 (PA2), heartbeat D13 (PB7).
#include <avr/io.h>

#include "board/leds.h"

namespace redarm {
namespace board {
namespace {
uint8_t state;
}

void leds_begin() {
  DDRA |= 0x07;
  PORTA &= (uint8_t)~0x07;
  DDRB |= (1 << PB7);
  PORTB &= (uint8_t)~(1 << PB7);
  state = 0;
}

void led_set(Led led, bool on) {
  if (on) state |= (uint8_t)(1 << led); else state &= (uint8_t)~(1 << led);
  if (led == kLedHeartbeat) {
    if (on) PORTB |= (1 << PB7); else PORTB &= (uint8_t)~(1 << PB7);
  } else {
    if (on) PORTA |= (uint8_t)(1 << led); else PORTA &= (uint8_t)~(1 << led);
  }
}

bool led_get(Led led) { return (state >> led) & 1; }

}  // namespace board
}  // namespace redarm
