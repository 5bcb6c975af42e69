// M112 spotted in a command port's byte stream as it arrives (Marlin's emergency parser): a
// line "M112", plain or numbered ("N7 M112*..."), stops the arm when its bytes come in, not
// when the lines queued or held ahead of it have been worked through.
#pragma once

#include <stdint.h>

namespace redarm {
namespace proto {

// Fed every byte that enters a command port's line (execution context: the receive ISR on the
// AVR, so a few compares a byte). feed() is true once, at the byte that ends "M112": a space,
// '*', ';', '\r' or '\n'. "M1120", "M112X" or "G1 M112" are not M112; case as the parser's.
struct EmergencyScan {
  enum State : uint8_t { kLineStart, kNumber, kAfterNumber, kM, kM1, kM11, kM112, kOther };
  uint8_t state;

  bool feed(uint8_t c) {
    if (c == '\n' || c == '\r') {
      const bool hit = state == kM112;
      state = kLineStart;
      return hit;
    }
    switch (state) {
      case kLineStart:
        if (c == 'N' || c == 'n') state = kNumber;
        else if (c == 'M' || c == 'm') state = kM;
        else if (c != ' ') state = kOther;
        return false;
      case kNumber:
        if (c == ' ') state = kAfterNumber;
        else if (c < '0' || c > '9') state = kOther;
        return false;
      case kAfterNumber:
        if (c == 'M' || c == 'm') state = kM;
        else if (c != ' ') state = kOther;
        return false;
      case kM: state = c == '1' ? kM1 : kOther; return false;
      case kM1: state = c == '1' ? kM11 : kOther; return false;
      case kM11: state = c == '2' ? kM112 : kOther; return false;
      case kM112:
        state = kOther;  // the rest of the line is the parser's
        return c == ' ' || c == '*' || c == ';';
      default: return false;
    }
  }
};

}  // namespace proto
}  // namespace redarm
