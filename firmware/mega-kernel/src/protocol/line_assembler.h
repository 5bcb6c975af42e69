// Per-port line assembly: bytes in, complete lines (or one error per bad line) out.
#pragma once

#include <stdint.h>

#include "protocol/command_table.h"

namespace redarm {
namespace proto {

class LineAssembler {
 public:
  enum Event : uint8_t {
    kNone = 0,   // byte taken, no line yet
    kLine,       // text() holds a complete line (without its end), NUL-terminated
    kTooLong,    // a line longer than REDARM_LINE_MAX ended
    kBadChar,    // a line with a byte outside printable ASCII ended
    kOverflow,   // a line during which received bytes were lost ended
  };

  LineAssembler() { reset(); }
  Event feed(uint8_t c);
  // The receive ring dropped bytes: the line being assembled is damaged.
  void mark_overflow() { damage_ |= kDamOverflow; }
  void reset();
  const char* text() const { return buf_; }
  // The line received so far, NUL-terminated (for parsing it while it arrives).
  const char* partial() {
    buf_[len_] = 0;
    return buf_;
  }
  uint8_t length() const { return len_; }  // of the line being assembled (0 after an end)

 private:
  enum : uint8_t { kDamTooLong = 1, kDamBadChar = 2, kDamOverflow = 4 };
  Event end_line();
  char buf_[REDARM_LINE_MAX + 1];
  uint8_t len_;
  uint8_t damage_;
  bool after_cr_;
};

}  // namespace proto
}  // namespace redarm
