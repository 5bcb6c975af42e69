// Linear pulse mappings of the two FT90M servos between their calibrated end pulses.
#include "motion/ft90m.h"

#include "kinematics/arm_defaults.h"

namespace redarm {
namespace motion {
namespace {

uint16_t lerp_us(uint16_t a, uint16_t b, float f) {
  if (!(f >= 0.0f)) f = 0.0f;  // NaN too
  if (f > 1.0f) f = 1.0f;
  return (uint16_t)((float)a + ((float)b - (float)a) * f + 0.5f);
}

}  // namespace

float z_min_mm() { return REDARM_Z_MIN_MM; }
float z_max_mm() { return REDARM_Z_MAX_MM; }
float z_home_mm() { return REDARM_Z_HOME_MM; }
float grip_home_pct() { return REDARM_GRIPPER_HOME_OPEN_PCT; }
bool z_in_range(float z_mm) { return z_mm >= REDARM_Z_MIN_MM && z_mm <= REDARM_Z_MAX_MM; }
bool grip_in_range(float pct) { return pct >= 0.0f && pct <= 100.0f; }

uint16_t z_to_us(const settings::Settings& s, float z_mm) {
  float span = REDARM_Z_MAX_MM - REDARM_Z_MIN_MM;
  return lerp_us(s.z_us_at_min, s.z_us_at_max, span > 0 ? (z_mm - REDARM_Z_MIN_MM) / span : 0);
}

uint16_t grip_to_us(const settings::Settings& s, float pct) {
  return lerp_us(s.grip_us_closed, s.grip_us_open, pct / 100.0f);
}

}  // namespace motion
}  // namespace redarm
