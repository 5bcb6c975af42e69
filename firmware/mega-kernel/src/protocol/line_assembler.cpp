// Line assembly: '\n', '\r' or "\r\n" end a line; damage is remembered and reported once.
#include "protocol/line_assembler.h"

namespace redarm {
namespace proto {

void LineAssembler::reset() {
  len_ = 0;
  damage_ = 0;
  after_cr_ = false;
  buf_[0] = 0;
}

LineAssembler::Event LineAssembler::end_line() {
  buf_[len_] = 0;
  uint8_t damage = damage_;
  len_ = 0;
  damage_ = 0;
  // Overflow first: lost bytes may have taken the real reason with them.
  if (damage & kDamOverflow) return kOverflow;
  if (damage & kDamBadChar) return kBadChar;
  if (damage & kDamTooLong) return kTooLong;
  return kLine;
}

LineAssembler::Event LineAssembler::feed(uint8_t c) {
  bool was_cr = after_cr_;
  after_cr_ = false;
  if (c == '\n') {
    if (was_cr) return kNone;  // the '\n' of "\r\n": the line ended at '\r'
    return end_line();
  }
  if (c == '\r') {
    after_cr_ = true;
    return end_line();
  }
  if (c == '\t') c = ' ';
  if (c < 0x20 || c > 0x7E) {
    damage_ |= kDamBadChar;
    return kNone;
  }
  if (len_ >= REDARM_LINE_MAX) {
    damage_ |= kDamTooLong;
    return kNone;
  }
  buf_[len_++] = (char)c;
  return kNone;
}

}  // namespace proto
}  // namespace redarm
