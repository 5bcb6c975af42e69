// G-code line parsing: line number and checksum, the command code, and its words.
#pragma once

#include <stdint.h>

#include "protocol/command_table.h"

namespace redarm {
namespace proto {

// Values of a word of type "type".
enum TypeWord : uint8_t { kTypeRR = 0, kTypeRL, kTypeLR, kTypeLL, kTypeAny, kTypeKeep };

// A value is only written when its letter is present (clearing all 26 costs ~30 us on the
// AVR, on every line): get() reads 0 for an absent letter.
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "Words::has reads present by bytes");
struct Words {
  uint32_t present;  // bit (letter - 'A')
  float value[26];
  // One byte of `present` against a byte mask: gcc turns a 32-bit mask test, even with a
  // constant letter, into a shift of `present` by the letter's index (a loop of up to 25
  // steps, ~150 cycles on the AVR at -Os; ~700 cycles per G0 before its jog). AVR and x86
  // are little-endian.
  bool has(char letter) const {
    const uint8_t i = (uint8_t)(letter - 'A');
    return (reinterpret_cast<const uint8_t*>(&present)[i >> 3] & (uint8_t)(1u << (i & 7))) != 0;
  }
  float get(char letter) const { return has(letter) ? value[letter - 'A'] : 0.0f; }
  float get_or(char letter, float fallback) const { return has(letter) ? value[letter - 'A'] : fallback; }
};

struct ParsedLine {
  char letter;      // 'G' or 'M'; 0 for an empty line
  uint16_t number;
  bool numbered;    // N<n> present
  bool has_checksum;
  bool checksum_ok;
  uint32_t line_number;
  Words words;
};

// Stage 1: framing (N and *checksum) and syntax; no knowledge of the table yet. `line` is
// modified (comment and checksum cut off). Returns Ok or syntax/bad_value/duplicate_word.
// `type_letters`: letters whose values are type names, asked for once the code is known.
typedef uint32_t (*TypeLettersFor)(char letter, uint16_t number);
Err parse_line(char* line, ParsedLine* out, TypeLettersFor type_letters);

// Stage 3 of parse_line, one word (letter, then its number or type name) at *pp after any
// spaces: Ok, an error, or kNoWord at the line's end (also used by early_parse.cpp).
constexpr Err kNoWord = (Err)0xFF;
Err parse_word(const char** pp, Words* words, uint32_t types);

// XOR of bytes, as Marlin computes the checksum of "N<n> ...".
uint8_t xor_checksum(const char* begin, const char* end);

// "RR".."LL", "ANY", "KEEP" (case-insensitive); false on anything else.
bool parse_type_word(const char* text, uint8_t len, uint8_t* out);

}  // namespace proto
}  // namespace redarm
