// Incremental compaction of the sequence log. Order of writes keeps the log readable after a
// reset at any point: a kept entry is copied over a dropped slot with its last byte (which
// holds the deleted flag) written last, then its old slot is marked deleted, and the header's
// new count goes last. A reset mid-way leaves a partial clear (at worst one point twice).
#include "settings/seq_clear.h"

#include "board/eeprom.h"
#include "settings/sequences.h"

namespace redarm {
namespace seq {
namespace {

constexpr uint8_t kReadsPerStep = 4;   // ~8 us each on the AVR

enum Phase : uint8_t { kIdle, kScan, kUnflag, kCopy, kValidate, kMark, kHeader };

struct Clear {
  Phase phase;
  uint8_t target;
  uint16_t in, out;           // log indices: reading at `in`, next kept entry goes to `out`
  uint8_t raw[kPointBytes];   // the entry being copied (or the header image)
  uint8_t byte;               // next byte of it to write
  uint8_t flag;               // the destination's byte 7 with the deleted flag set
} c;

uint16_t addr_of(uint16_t index) { return kPointsAddr + index * kPointBytes; }

// Writes bytes[byte..n) at addr[byte..n), skipping unchanged bytes; one real write per call
// at most. True when all of them are in place.
bool write_some(uint16_t addr, const uint8_t* bytes, uint8_t n) {
  while (c.byte < n) {
    uint8_t now;
    board::eeprom_read((uint16_t)(addr + c.byte), &now, 1);
    if (now == bytes[c.byte]) {
      ++c.byte;
      continue;
    }
    if (!board::eeprom_ready()) return false;
    board::eeprom_update((uint16_t)(addr + c.byte), &bytes[c.byte], 1);
    ++c.byte;
    return c.byte == n;
  }
  return true;
}

void start_header() {
  header_image(c.out, c.raw);
  c.byte = 0;
  c.phase = kHeader;
}

}  // namespace

bool clearing() { return c.phase != kIdle; }

bool clear_begin(uint8_t s) {
  if (c.phase != kIdle || s >= kSequences) return false;
  c.target = s;
  c.in = c.out = 0;
  c.phase = kScan;
  return true;
}

bool clear_step() {
  switch (c.phase) {
    case kIdle: return true;
    case kScan:
      for (uint8_t i = 0; i < kReadsPerStep; ++i) {
        if (c.in >= used()) {
          start_header();
          return false;
        }
        board::eeprom_read(addr_of(c.in), c.raw, kPointBytes);
        // By the tag byte, as count() does: no float decode in a step.
        const uint8_t t = c.raw[kTagByte];
        const bool keep = !(t & kDeletedMask) && tag_sequence(t) != c.target;
        if (!keep) {
          ++c.in;
        } else if (c.out == c.in) {
          ++c.in;
          ++c.out;
        } else {
          // The destination (a dropped entry) reads "deleted" while the copy is partial.
          board::eeprom_read((uint16_t)(addr_of(c.out) + kPointBytes - 1), &c.flag, 1);
          c.flag |= kDeletedMask;
          c.byte = 0;
          c.phase = kUnflag;
          return false;
        }
      }
      return false;
    case kUnflag:
      if (!write_some((uint16_t)(addr_of(c.out) + kPointBytes - 1), &c.flag, 1)) return false;
      c.byte = 0;
      c.phase = kCopy;
      return false;
    case kCopy:  // bytes 0..6
      if (!write_some(addr_of(c.out), c.raw, kPointBytes - 1)) return false;
      c.phase = kValidate;
      return false;
    case kValidate:  // byte 7 last: the entry is whole when it stops reading "deleted"
      if (!write_some(addr_of(c.out), c.raw, kPointBytes)) return false;
      c.raw[kPointBytes - 1] |= kDeletedMask;
      c.byte = kPointBytes - 1;
      c.phase = kMark;
      return false;
    case kMark:
      if (!write_some(addr_of(c.in), c.raw, kPointBytes)) return false;
      ++c.in;
      ++c.out;
      c.phase = kScan;
      return false;
    case kHeader:
      if (!write_some(kHeaderAddr, c.raw, kHeaderBytes)) return false;
      set_used(c.out);
      c.phase = kIdle;
      return true;
  }
  return true;
}

}  // namespace seq
}  // namespace redarm
