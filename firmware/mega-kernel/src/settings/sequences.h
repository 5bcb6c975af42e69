// Stored sequences: a log of 8-byte points in the EEPROM after the settings, shared by up
// to 8 sequences. Appending writes 8 bytes; clearing compacts the log.
#pragma once

#include <stdint.h>

#include "settings/settings.h"

namespace redarm {
namespace seq {

constexpr uint8_t kSequences = 8;
constexpr uint16_t kHeaderAddr = 128;
constexpr uint16_t kPointsAddr = 136;
constexpr uint16_t kPointBytes = 8;
constexpr uint16_t kCapacity = (4096 - kPointsAddr) / kPointBytes;  // 495 points

struct Point {
  float joint_rad[4];
  float z_mm;
  float grip_pct;
  bool linear;  // replay with a G1 line (else a G0)
};

// 4 joints x 11 bits over their limits (0.09 deg for +-90: finer than the servo's 0.325),
// Z 8 bits over its range, gripper 7 bits, sequence 3 bits, G1 flag, deleted flag.
void encode(const Point& p, uint8_t seq, uint8_t out[kPointBytes]);
bool decode(const uint8_t in[kPointBytes], uint8_t* seq, Point* p);  // false: deleted

// The last byte of a point alone says whose it is: bits 59..61 (its bits 3..5) the sequence,
// bit 63 (its top bit) deleted. Counting and skipping read that one byte, never the floats:
// a decode is ~0.5 ms on the AVR, and 8 counts of a full log decoded took past the watchdog.
constexpr uint8_t kTagByte = kPointBytes - 1;
constexpr uint8_t kDeletedMask = 0x80;
inline uint8_t tag_sequence(uint8_t tag) { return (tag >> 3) & 7; }
inline bool tag_live(uint8_t tag, uint8_t seq) {
  return !(tag & kDeletedMask) && tag_sequence(tag) == seq;
}
uint8_t tag(uint16_t index);  // one EEPROM byte: the tag of log entry `index`

// Reads the header; a missing or damaged one starts an empty log. Blank: the header bytes are
// erased (never written); Crc: anything else invalid (a torn write, a flipped bit), so the
// points that were there are lost and the kernel warns. Never Version.
settings::LoadResult begin();
uint16_t used();  // log entries
uint16_t count(uint8_t seq);  // one byte read per entry
void count_all(uint16_t out[kSequences]);  // every sequence's count in one pass
bool append(uint8_t seq, const Point& p);  // false when the store is full
// Iterates the points of `seq`: start with *cursor = 0; false at the end.
bool next(uint8_t seq, uint16_t* cursor, Point* p);
// kSequences = all (one header write); one sequence: the incremental clear of seq_clear.h
// run to its end (blocking: for tests and tools; the kernel steps it from its loop).
void clear(uint8_t seq);
bool header_was_valid();

// For seq_clear: the header's bytes for a new count, and adopting it once written.
constexpr uint8_t kHeaderBytes = 6;
void header_image(uint16_t count, uint8_t out[kHeaderBytes]);
void set_used(uint16_t count);

}  // namespace seq
}  // namespace redarm
