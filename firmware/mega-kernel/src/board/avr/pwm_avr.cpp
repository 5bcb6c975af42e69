// Timer1 fast PWM (mode 14, TOP = ICR1) at 50 Hz with 0.5 us steps: OC1A = D11 (Z stage),
// OC1B = D12 (gripper). A width of 0 disconnects the pin (no pulses: the servo goes limp).
#include <avr/io.h>
#include <util/atomic.h>

#include "board/pwm.h"

namespace redarm {
namespace board {
namespace {
uint16_t width_us[2];
constexpr uint16_t kTop = 39999;  // 16 MHz / 8 / 40000 = 50 Hz
}  // namespace

void pwm_begin() {
  DDRB |= (1 << PB5) | (1 << PB6);
  PORTB &= (uint8_t) ~((1 << PB5) | (1 << PB6));
  TCCR1B = 0;
  TCCR1A = (1 << WGM11);
  ICR1 = kTop;
  TCNT1 = 0;
  TCCR1B = (1 << WGM13) | (1 << WGM12) | (1 << CS11);
}

void pwm_set_us(PwmChannel ch, uint16_t us) {
  if (us > 2600) us = 2600;
  width_us[ch] = us;
  uint8_t com = ch == kPwmZ ? (1 << COM1A1) : (1 << COM1B1);
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
    if (us == 0) {
      TCCR1A &= (uint8_t)~com;
    } else {
      if (ch == kPwmZ) OCR1A = us * 2; else OCR1B = us * 2;
      TCCR1A |= com;
    }
  }
}

uint16_t pwm_get_us(PwmChannel ch) { return width_us[ch]; }

}  // namespace board
}  // namespace redarm
