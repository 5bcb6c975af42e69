// FT90M micro servos: Z stage height (mm) and gripper opening (%) to pulse widths (us),
// through the calibration in settings. Out-of-range values are clamped here only after the
// command layer has refused them, so no pulse outside the calibrated span is ever produced.
#pragma once

#include <stdint.h>

#include "settings/settings.h"

namespace redarm {
namespace motion {

float z_min_mm();
float z_max_mm();
float z_home_mm();
float grip_home_pct();
bool z_in_range(float z_mm);
bool grip_in_range(float pct);
uint16_t z_to_us(const settings::Settings& s, float z_mm);
uint16_t grip_to_us(const settings::Settings& s, float pct);

}  // namespace motion
}  // namespace redarm
