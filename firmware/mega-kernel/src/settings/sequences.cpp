// Sequence log in EEPROM: header {magic, count, crc}, then packed points in recording order.
#include "settings/sequences.h"

#include <string.h>

#include "board/eeprom.h"
#include "board/system.h"
#include "kinematics/kinematics.h"
#include "motion/ft90m.h"
#include "settings/seq_clear.h"
#include "settings/settings.h"

namespace redarm {
namespace seq {
namespace {

constexpr uint16_t kMagic = 0x5153;  // "SQ"
// 2046 steps (not 2047) so the middle of a symmetric range, joint angle 0, is exact.
constexpr uint32_t kJointSteps = 2046;
struct Header {
  uint16_t magic;
  uint16_t count;
  uint16_t crc;
};
Header header;
static_assert(sizeof(Header) == kHeaderBytes, "header layout");
bool valid_at_boot;

void write_header() {
  header.magic = kMagic;
  header.crc = settings::crc16((const uint8_t*)&header, 4);
  board::eeprom_update(kHeaderAddr, &header, sizeof(header));
}

uint32_t quantise(float v, float lo, float hi, uint32_t max) {
  float f = hi > lo ? (v - lo) / (hi - lo) : 0.0f;
  if (!(f >= 0.0f)) f = 0.0f;
  if (f > 1.0f) f = 1.0f;
  return (uint32_t)(f * max + 0.5f);
}

float expand(uint32_t q, float lo, float hi, uint32_t max) { return lo + (hi - lo) * q / max; }

}  // namespace

void encode(const Point& p, uint8_t s, uint8_t out[kPointBytes]) {
  const kin::ArmModel& arm = kin::default_arm();
  uint64_t bits = 0;
  for (uint8_t j = 0; j < 4; ++j) {
    bits |= (uint64_t)quantise(p.joint_rad[j], arm.min_rad[j], arm.max_rad[j], kJointSteps) << (11 * j);
  }
  bits |= (uint64_t)quantise(p.z_mm, motion::z_min_mm(), motion::z_max_mm(), 255) << 44;
  bits |= (uint64_t)quantise(p.grip_pct, 0.0f, 100.0f, 127) << 52;
  bits |= (uint64_t)(s & 7) << 59;
  if (p.linear) bits |= (uint64_t)1 << 62;
  for (uint8_t i = 0; i < kPointBytes; ++i) out[i] = (uint8_t)(bits >> (8 * i));
}

bool decode(const uint8_t in[kPointBytes], uint8_t* s, Point* p) {
  const kin::ArmModel& arm = kin::default_arm();
  uint64_t bits = 0;
  for (uint8_t i = 0; i < kPointBytes; ++i) bits |= (uint64_t)in[i] << (8 * i);
  for (uint8_t j = 0; j < 4; ++j) {
    p->joint_rad[j] = expand((uint32_t)(bits >> (11 * j)) & 2047, arm.min_rad[j], arm.max_rad[j], kJointSteps);
  }
  p->z_mm = expand((uint32_t)(bits >> 44) & 255, motion::z_min_mm(), motion::z_max_mm(), 255);
  p->grip_pct = expand((uint32_t)(bits >> 52) & 127, 0.0f, 100.0f, 127);
  *s = (uint8_t)(bits >> 59) & 7;
  p->linear = (bits >> 62) & 1;
  return !((bits >> 63) & 1);
}

settings::LoadResult begin() {
  board::eeprom_read(kHeaderAddr, &header, sizeof(header));
  valid_at_boot = header.magic == kMagic && header.count <= kCapacity &&
                  header.crc == settings::crc16((const uint8_t*)&header, 4);
  if (valid_at_boot) return settings::LoadResult::Ok;
  // The whole header erased is a new board; a flipped byte of it is damage.
  const bool blank = settings::erased(&header, sizeof(header));
  header.count = 0;
  write_header();
  return blank ? settings::LoadResult::Blank : settings::LoadResult::Crc;
}

bool header_was_valid() { return valid_at_boot; }
uint16_t used() { return header.count; }

uint8_t tag(uint16_t index) {
  uint8_t t;
  board::eeprom_read((uint16_t)(kPointsAddr + index * kPointBytes + kTagByte), &t, 1);
  return t;
}

uint16_t count(uint8_t s) {
  uint16_t n = 0;
  for (uint16_t i = 0; i < header.count; ++i) n += tag_live(tag(i), s);
  return n;
}

void count_all(uint16_t out[kSequences]) {
  memset(out, 0, kSequences * sizeof(out[0]));
  for (uint16_t i = 0; i < header.count; ++i) {
    const uint8_t t = tag(i);
    if (!(t & kDeletedMask)) ++out[tag_sequence(t)];
  }
}

bool append(uint8_t s, const Point& p) {
  if (header.count >= kCapacity) return false;
  uint8_t raw[kPointBytes];
  encode(p, s, raw);
  board::eeprom_update(kPointsAddr + header.count * kPointBytes, raw, kPointBytes);
  ++header.count;
  write_header();
  // Up to 12 changed bytes at ~3.4 ms each on the AVR (the simulator writes at once), and a
  // batch of M2410 lines can all run in one loop pass: ~25 of them would outlast the watchdog.
  board::watchdog_kick();
  return true;
}

bool next(uint8_t s, uint16_t* cursor, Point* p) {
  while (*cursor < header.count) {
    const uint16_t i = (*cursor)++;
    if (!tag_live(tag(i), s)) continue;  // another sequence's point: not decoded
    uint8_t raw[kPointBytes];
    board::eeprom_read(kPointsAddr + i * kPointBytes, raw, kPointBytes);
    uint8_t which;
    if (decode(raw, &which, p) && which == s) return true;
  }
  return false;
}

void header_image(uint16_t count, uint8_t out[kHeaderBytes]) {
  Header h;
  h.magic = kMagic;
  h.count = count;
  h.crc = settings::crc16((const uint8_t*)&h, 4);
  memcpy(out, &h, sizeof(h));
}

void set_used(uint16_t count) { header.count = count; }

void clear(uint8_t s) {
  if (s >= kSequences) {
    header.count = 0;
    write_header();
    return;
  }
  if (!clear_begin(s)) return;
  while (!clear_step()) board::watchdog_kick();
}

}  // namespace seq
}  // namespace redarm
