// Board seam: the two FT90M servo pulses (Timer1 hardware PWM, 50 Hz): Z stage and gripper.
#pragma once

#include <stdint.h>

namespace redarm {
namespace board {

enum PwmChannel : uint8_t { kPwmZ = 0, kPwmGripper = 1 };  // D11 (OC1A), D12 (OC1B)

void pwm_begin();
// Pulse width in microseconds; 0 stops the pulses (servo limp).
void pwm_set_us(PwmChannel ch, uint16_t us);
uint16_t pwm_get_us(PwmChannel ch);

}  // namespace board
}  // namespace redarm
