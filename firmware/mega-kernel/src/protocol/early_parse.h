// Parsing a line while it arrives, so its newline leaves only its last word to parse.
#pragma once

#include <stdint.h>

#include "protocol/gcode.h"

namespace redarm {
namespace proto {

// Parsing a plain line (no N, no *checksum, no ;comment) while it arrives: the code, then each
// word once the space after it has come, so at the line's end only its last word is left
// (~45 us per word on the AVR, on the path from a G0's newline to its jog). Anything else,
// and any error, is left to parse_line on the whole line, so the results are the same.
struct EarlyParse {
  enum State : uint8_t { kStart, kWords, kOff };
  State state;
  uint8_t pos;      // where the unparsed text starts
  uint8_t scanned;  // text checked for '*' and ';' so far
  uint32_t types;   // the command's type-name letters
};
void early_reset(EarlyParse* e);
// text: the line so far, NUL-terminated, after a space was received; fills `out`.
void early_advance(EarlyParse* e, ParsedLine* out, const char* text, TypeLettersFor type_letters);
// At the line's end: parses the rest into `out`; false when parse_line must do the whole line.
bool early_finish(EarlyParse* e, ParsedLine* out, const char* line, Err* result);

}  // namespace proto
}  // namespace redarm
