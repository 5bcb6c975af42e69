// Settings defaults, CRC and the EEPROM image (validated before use, defaults otherwise).
#include "settings/settings.h"

#include <stddef.h>
#include <string.h>

#include "board/eeprom.h"
#include "kinematics/arm_defaults.h"

namespace redarm {
namespace settings {
namespace {

Settings the_settings;
constexpr float kPi = 3.14159265f;
constexpr float kDegPerRad = 180.0f / kPi;

}  // namespace

Settings& current() { return the_settings; }

const char* load_result_name(LoadResult r) {
  switch (r) {
    case LoadResult::Ok: return "ok";
    case LoadResult::Blank: return "blank";
    case LoadResult::Version: return "version";
    default: return "crc";
  }
}

uint16_t crc16(const uint8_t* data, uint16_t n) {
  uint16_t crc = 0xFFFF;
  for (uint16_t i = 0; i < n; ++i) {
    crc ^= (uint16_t)data[i] << 8;
    for (uint8_t b = 0; b < 8; ++b) crc = (crc & 0x8000) ? (uint16_t)((crc << 1) ^ 0x1021) : (uint16_t)(crc << 1);
  }
  return crc;
}

float joint_speed_limit_deg_s(uint8_t joint) {
  static const float kMax[4] = REDARM_ARM_MAX_SPEED_RAD_S;
  return kMax[joint & 3] * kDegPerRad;
}

void defaults(Settings* s) {
  static const float kZero[4] = REDARM_ARM_ZERO_OFFSET_RAD;
  static const int8_t kDir[4] = REDARM_ARM_DIRECTION;
  static const uint8_t kId[4] = REDARM_ARM_SERVO_ID;
  memset(s, 0, sizeof(*s));
  s->magic = kMagic;
  s->version = kVersion;
  s->size = sizeof(Settings);
  for (uint8_t j = 0; j < 4; ++j) {
    s->zero_deg[j] = kZero[j] * kDegPerRad;
    s->direction[j] = kDir[j] < 0 ? -1 : 1;
    s->servo_id[j] = kId[j];
    s->max_speed_deg_s[j] = joint_speed_limit_deg_s(j);
  }
  s->z_speed_mm_s = 40.0f;
  s->z_us_at_min = REDARM_Z_PULSE_AT_MIN_US;
  s->z_us_at_max = REDARM_Z_PULSE_AT_MAX_US;
  s->grip_us_closed = REDARM_GRIPPER_CLOSED_US;
  s->grip_us_open = REDARM_GRIPPER_OPEN_US;
}

bool ids_distinct(const uint8_t id[4]) {
  for (uint8_t a = 0; a < 4; ++a) {
    for (uint8_t b = a + 1; b < 4; ++b) {
      if (id[a] == id[b]) return false;
    }
  }
  return true;
}

bool erased(const void* bytes, uint8_t n) {
  const uint8_t* b = (const uint8_t*)bytes;
  for (uint8_t i = 0; i < n; ++i) {
    if (b[i] != 0xFF) return false;
  }
  return true;
}

LoadResult load(Settings* s) {
  Settings image;
  board::eeprom_read(kEepromAddr, &image, sizeof(image));
  LoadResult r = LoadResult::Ok;
  if (image.magic != kMagic) {
    // Blank only when erased: zeros or another program's bytes are damage.
    r = erased(&image.magic, sizeof(image.magic)) ? LoadResult::Blank : LoadResult::Crc;
  } else if (image.version != kVersion || image.size != sizeof(Settings)) {
    r = LoadResult::Version;
  } else if (crc16((const uint8_t*)&image, offsetof(Settings, crc)) != image.crc) {
    r = LoadResult::Crc;
  }
  if (r == LoadResult::Ok) {
    // A valid CRC over values out of range (another firmware's bug) still gets defaults.
    for (uint8_t j = 0; j < 4; ++j) {
      bool ok = image.servo_id[j] >= 1 && image.servo_id[j] <= 253 &&
                (image.direction[j] == 1 || image.direction[j] == -1) &&
                image.zero_deg[j] >= -kZeroMaxDeg && image.zero_deg[j] <= kZeroMaxDeg &&
                image.max_speed_deg_s[j] > 0 &&
                image.max_speed_deg_s[j] <= joint_speed_limit_deg_s(j);
      if (!ok) r = LoadResult::Crc;
    }
    // What M2510 and M2520 refuse too.
    if (!ids_distinct(image.servo_id) || !pulses_distinct(image.z_us_at_min, image.z_us_at_max) ||
        !pulses_distinct(image.grip_us_closed, image.grip_us_open))
      r = LoadResult::Crc;
    if (!(image.z_speed_mm_s > 0 && image.z_speed_mm_s <= kZSpeedMaxMmS)) r = LoadResult::Crc;
    const uint16_t pulses[4] = {image.z_us_at_min, image.z_us_at_max, image.grip_us_closed,
                                image.grip_us_open};
    for (uint16_t us : pulses) {
      if (us < kPulseMinUs || us > kPulseMaxUs) r = LoadResult::Crc;
    }
  }
  if (r == LoadResult::Ok) {
    *s = image;
  } else {
    defaults(s);
  }
  return r;
}

void save(Settings* s) {
  s->magic = kMagic;
  s->version = kVersion;
  s->size = sizeof(Settings);
  s->crc = crc16((const uint8_t*)s, offsetof(Settings, crc));
  board::eeprom_update(kEepromAddr, s, sizeof(*s));
}

}  // namespace settings
}  // namespace redarm
