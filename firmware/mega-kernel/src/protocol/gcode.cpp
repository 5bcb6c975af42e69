// G-code parsing stages: strip comment, check framing (N, *), then words (letter + value).
#include "protocol/gcode.h"

#include <string.h>

namespace redarm {
namespace proto {
namespace {

constexpr float kMaxAbsValue = 1.0e7f;

inline char upper(char c) { return (c >= 'a' && c <= 'z') ? (char)(c - 32) : c; }
inline bool is_digit(char c) { return c >= '0' && c <= '9'; }
inline const char* skip_spaces(const char* p) {
  while (*p == ' ') ++p;
  return p;
}

// 10^n for n <= 9 is exact in float: one correctly rounded division turns the digits into the
// value, as strtof would, instead of one division (and one rounding) per decimal digit.
inline float pow10_exact(int8_t n) {
  uint32_t p = 1;
  while (n-- > 0) p *= 10;
  return (float)p;
}

// bit (letter - 'A') without a 32-bit shift by a variable count (a loop of up to 25 steps on
// the AVR): only the byte that holds the bit is shifted.
inline uint32_t letter_bit(uint8_t index) {
  union {
    uint32_t word;
    uint8_t bytes[4];
  } u;
  u.word = 0;
  u.bytes[index >> 3] = (uint8_t)(1u << (index & 7));  // AVR and x86 are little-endian
  return u.word;
}

// [+-]digits[.digits]: no exponent, no inf/nan; false when nothing numeric was read.
// `big` (optional): the magnitude exceeds kMaxAbsValue, found on the digits, not by float
// comparisons (~5 us each on the AVR).
// Inlined into parse_word (the path from a G0's newline to its jog): no second call frame.
inline __attribute__((always_inline)) bool parse_number(const char** pp, float* out, bool* integral,
                                                      bool* big = nullptr) {
  const char* p = *pp;
  bool neg = false;
  if (*p == '+' || *p == '-') neg = (*p++ == '-');
  uint32_t mant = 0;
  int8_t exp10 = 0;
  uint8_t digits = 0;
  bool any = false;
  while (is_digit(*p)) {
    any = true;
    if (digits < 9) {
      mant = mant * 10 + (uint32_t)(*p - '0');
      if (mant) ++digits;
    } else {
      ++exp10;  // beyond float precision: keep the magnitude
    }
    ++p;
  }
  const uint32_t int_part = mant;
  const bool int_overflow = exp10 > 0;
  *integral = true;
  if (*p == '.') {
    ++p;
    while (is_digit(*p)) {
      any = true;
      if (digits < 9) {
        mant = mant * 10 + (uint32_t)(*p - '0');
        if (mant) ++digits;
        --exp10;
        if (*p != '0') *integral = false;
      } else if (*p != '0') {
        *integral = false;
      }
      ++p;
    }
  }
  if (!any) return false;
  float v = (float)mant;
  // Zeros after the point before the first digit that counts add places without digits:
  // past 9 places 10^n overflowed 32 bits ("A0.0500000000" read 0.35, 32 zeros a NaN), so
  // the places beyond 9 go first, by exact 1e9 steps.
  while (exp10 < -9) {
    v /= 1.0e9f;
    exp10 = (int8_t)(exp10 + 9);
  }
  if (exp10 < 0) v = v / pow10_exact((int8_t)-exp10);
  while (exp10 > 0) { v *= 10.0f; --exp10; }
  if (big) {
    const uint32_t kMax = (uint32_t)kMaxAbsValue;
    *big = int_overflow || int_part > kMax || (int_part == kMax && !*integral);
  }
  *out = neg ? -v : v;
  *pp = p;
  return true;
}

}  // namespace

Err parse_word(const char** pp, Words* words, uint32_t types) {
  const char* p = skip_spaces(*pp);
  if (*p == 0) {
    *pp = p;
    return kNoWord;
  }
  char w = upper(*p++);
  if (w < 'A' || w > 'Z') return Err::syntax;
  uint32_t bit = letter_bit((uint8_t)(w - 'A'));
  if (words->present & bit) return Err::duplicate_word;
  p = skip_spaces(p);
  float v;
  if (types & bit) {
    const char* start = p;
    while (upper(*p) >= 'A' && upper(*p) <= 'Z') ++p;
    uint8_t t;
    if (!parse_type_word(start, (uint8_t)(p - start), &t)) return Err::bad_value;
    v = t;
  } else {
    bool integral, big;
    if (!parse_number(&p, &v, &integral, &big)) return Err::syntax;
    if (big) return Err::bad_value;
  }
  words->present |= bit;
  words->value[w - 'A'] = v;
  *pp = p;
  return Err::Ok;
}


uint8_t xor_checksum(const char* begin, const char* end) {
  uint8_t cs = 0;
  for (const char* p = begin; p < end; ++p) cs ^= (uint8_t)*p;
  return cs;
}

bool parse_type_word(const char* text, uint8_t len, uint8_t* out) {
  static const char kNames[][5] = {"RR", "RL", "LR", "LL", "ANY", "KEEP"};
  for (uint8_t i = 0; i < 6; ++i) {
    if (strlen(kNames[i]) != len) continue;
    bool same = true;
    for (uint8_t k = 0; k < len; ++k) same = same && upper(text[k]) == kNames[i][k];
    if (same) {
      *out = i;
      return true;
    }
  }
  return false;
}

Err parse_line(char* line, ParsedLine* out, TypeLettersFor type_letters) {
  out->letter = 0;
  out->number = 0;
  out->numbered = out->has_checksum = out->checksum_ok = false;
  out->line_number = 0;
  out->words.present = 0;  // values are written only for present letters (see Words)
  // Stage 1: comment, checksum, line number; one pass finds the ';' and the last '*' before it.
  char* star = nullptr;
  for (char* c = line; *c; ++c) {
    if (*c == ';') {
      *c = 0;
      break;
    }
    if (*c == '*') star = c;
  }
  if (star) {
    const char* q = star + 1;
    float cs;
    bool integral;
    q = skip_spaces(q);
    out->has_checksum = true;
    // A malformed checksum is a damaged line (so the host is asked to resend), not a syntax
    // error.
    out->checksum_ok = parse_number(&q, &cs, &integral) && integral && cs >= 0 && cs <= 255 &&
                       *skip_spaces(q) == 0 && xor_checksum(line, star) == (uint8_t)cs;
    *star = 0;
  }
  const char* p = skip_spaces(line);
  if (upper(*p) == 'N' && is_digit(p[1])) {
    ++p;
    uint32_t n = 0;
    while (is_digit(*p)) {
      if (n > 99999999u) return Err::bad_value;
      n = n * 10 + (uint32_t)(*p++ - '0');
    }
    out->numbered = true;
    out->line_number = n;
    p = skip_spaces(p);
  }
  if (*p == 0) return Err::Ok;  // empty (or comment/number only)

  // Stage 2: the command code.
  // The code's digits as an integer (no float conversion and comparisons: ~25 us on the AVR);
  // "G1.0" and the like are still accepted as integral, "G1.5" is a syntax error.
  char letter = upper(*p++);
  if (letter != 'G' && letter != 'M') return Err::unknown_command;
  uint32_t code = 0;
  if (!is_digit(*p)) return Err::syntax;
  while (is_digit(*p)) {
    code = code * 10 + (uint32_t)(*p++ - '0');
    if (code > 65535) return Err::syntax;
  }
  if (*p == '.') {
    ++p;
    while (*p == '0') ++p;
    if (is_digit(*p)) return Err::syntax;
  }
  out->letter = letter;
  out->number = (uint16_t)code;
  uint32_t types = type_letters ? type_letters(letter, out->number) : 0;

  // Stage 3: words.
  for (;;) {
    Err e = parse_word(&p, &out->words, types);
    if (e == kNoWord) return Err::Ok;
    if (e != Err::Ok) return e;
  }
}

}  // namespace proto
}  // namespace redarm
