// Settings kept in RAM and stored in EEPROM with a version and a CRC: calibration, servo
// IDs, speeds and the FT90M pulse calibration. Defaults come from config/arm.json.
#pragma once

#include <stdint.h>

namespace redarm {
namespace settings {

constexpr uint8_t kVersion = 1;
constexpr uint16_t kMagic = 0x5241;  // "RA"
constexpr uint16_t kEepromAddr = 0;   // 128 bytes reserved; sequences follow
constexpr uint16_t kEepromBytes = 128;

struct Settings {
  uint16_t magic;
  uint8_t version;
  uint8_t size;                 // sizeof(Settings): a layout change is caught as "version"
  float zero_deg[4];            // servo angle at joint angle 0
  int8_t direction[4];          // +1 or -1
  uint8_t servo_id[4];          // HerkuleX IDs, 1..253
  float max_speed_deg_s[4];     // within the joint's limit from config/arm.json
  float z_speed_mm_s;
  uint16_t z_us_at_min;         // FT90M pulse at Z min and Z max
  uint16_t z_us_at_max;
  uint16_t grip_us_closed;      // FT90M pulse closed and open
  uint16_t grip_us_open;
  uint16_t crc;                 // CRC-16/CCITT of everything before it
};
static_assert(sizeof(Settings) <= kEepromBytes, "settings must fit their EEPROM area");

enum class LoadResult : uint8_t { Ok = 0, Blank, Version, Crc };
const char* load_result_name(LoadResult r);  // "ok", "blank", "version", "crc"

// Limits of the values (checked by the M-codes that set them).
constexpr uint16_t kPulseMinUs = 500;
constexpr uint16_t kPulseMaxUs = 2500;
constexpr float kZSpeedMaxMmS = 200.0f;
constexpr float kZeroMaxDeg = 60.0f;  // a zero offset beyond this is a mounting error

// Rules M2510/M2520 and load share: IDs that do not collide on the bus, a pulse mapping of
// two distinct ends; an EEPROM area still erased (the chip's 0xFF, never written).
bool ids_distinct(const uint8_t id[4]);
inline bool pulses_distinct(uint16_t lo_us, uint16_t hi_us) { return lo_us != hi_us; }
bool erased(const void* bytes, uint8_t n);

void defaults(Settings* s);
float joint_speed_limit_deg_s(uint8_t joint);  // from arm_defaults.h
// Reads the EEPROM image; anything but Ok leaves *s at the defaults.
LoadResult load(Settings* s);
void save(Settings* s);  // fills in magic, version, size and crc
uint16_t crc16(const uint8_t* data, uint16_t n);

Settings& current();  // the kernel's one copy

}  // namespace settings
}  // namespace redarm
