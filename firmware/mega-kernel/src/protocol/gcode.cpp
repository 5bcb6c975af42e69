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

// [+-]digits[.digits]: no exponent, no inf/nan; false when nothing numeric was read.
bool parse_number(const char** pp, float* out, bool* integral) {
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
  while (exp10 > 0) { v *= 10.0f; --exp10; }
  while (exp10 < 0) { v /= 10.0f; ++exp10; }
  *out = neg ? -v : v;
  *pp = p;
  return true;
}

}  // namespace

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
  memset(out, 0, sizeof(*out));
  // Stage 1: comment, checksum, line number.
  char* semi = strchr(line, ';');
  if (semi) *semi = 0;
  char* star = strrchr(line, '*');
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
  char letter = upper(*p++);
  float code;
  bool integral;
  if ((letter != 'G' && letter != 'M') || !parse_number(&p, &code, &integral) || !integral ||
      code < 0 || code > 65535) {
    return letter == 'G' || letter == 'M' ? Err::syntax : Err::unknown_command;
  }
  out->letter = letter;
  out->number = (uint16_t)code;
  uint32_t types = type_letters ? type_letters(letter, out->number) : 0;

  // Stage 3: words.
  for (;;) {
    p = skip_spaces(p);
    if (*p == 0) break;
    char w = upper(*p++);
    if (w < 'A' || w > 'Z') return Err::syntax;
    uint32_t bit = (uint32_t)1 << (w - 'A');
    if (out->words.present & bit) return Err::duplicate_word;
    p = skip_spaces(p);
    float v;
    if (types & bit) {
      const char* start = p;
      while (upper(*p) >= 'A' && upper(*p) <= 'Z') ++p;
      uint8_t t;
      if (!parse_type_word(start, (uint8_t)(p - start), &t)) return Err::bad_value;
      v = t;
    } else if (!parse_number(&p, &v, &integral)) {
      return Err::syntax;
    } else if (v > kMaxAbsValue || v < -kMaxAbsValue) {
      return Err::bad_value;
    }
    out->words.present |= bit;
    out->words.value[w - 'A'] = v;
  }
  return Err::Ok;
}

}  // namespace proto
}  // namespace redarm
