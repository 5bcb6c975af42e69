// The early parse: the plain form "G<n> word word ..." only, each word at the space after it;
// any other form, and any error, falls back to parse_line on the whole line.
#include "protocol/early_parse.h"

#include <string.h>

namespace redarm {
namespace proto {
namespace {

inline char upper(char c) { return (c >= 'a' && c <= 'z') ? (char)(c - 32) : c; }
inline bool is_digit(char c) { return c >= '0' && c <= '9'; }
inline const char* skip_spaces(const char* p) {
  while (*p == ' ') ++p;
  return p;
}

}  // namespace

void early_reset(EarlyParse* e) {
  e->state = EarlyParse::kStart;
  e->pos = e->scanned = 0;
}

void early_advance(EarlyParse* e, ParsedLine* out, const char* text, TypeLettersFor type_letters) {
  if (e->state == EarlyParse::kOff) return;
  for (const char* c = text + e->scanned; *c; ++c) {
    if (*c == '*' || *c == ';') {  // checksum or comment: the whole line is parsed at its end
      e->state = EarlyParse::kOff;
      return;
    }
  }
  e->scanned = (uint8_t)strlen(text);
  const char* p = text + e->pos;
  if (e->state == EarlyParse::kStart) {
    p = skip_spaces(p);
    const char letter = upper(*p);
    if (*p == 0) return;
    // Only the plain form "G<digits> " or "M<digits> ": anything else (N, errors) at the end.
    if ((letter != 'G' && letter != 'M') || !is_digit(p[1])) {
      e->state = EarlyParse::kOff;
      return;
    }
    ++p;
    uint32_t code = 0;
    while (is_digit(*p) && code <= 65535) code = code * 10 + (uint32_t)(*p++ - '0');
    if (*p != ' ' || code > 65535) {
      e->state = EarlyParse::kOff;
      return;
    }
    out->letter = letter;
    out->number = (uint16_t)code;
    out->numbered = out->has_checksum = out->checksum_ok = false;
    out->line_number = 0;
    out->words.present = 0;
    e->types = type_letters ? type_letters(letter, out->number) : 0;
    e->state = EarlyParse::kWords;
    e->pos = (uint8_t)(p - text);
  }
  // Words followed by the space just received are complete; a letter still waiting for its
  // value ("A ") is left for the next space.
  for (;;) {
    const char* start = skip_spaces(p);
    if (*start == 0) break;
    const char* q = start + 1;
    if (*skip_spaces(q) == 0) break;
    Err r = parse_word(&p, &out->words, e->types);
    if (r != Err::Ok) {  // the parse at the line's end reports it (with the same code)
      e->state = EarlyParse::kOff;
      return;
    }
    e->pos = (uint8_t)(p - text);
  }
}

bool early_finish(EarlyParse* e, ParsedLine* out, const char* line, Err* result) {
  if (e->state != EarlyParse::kWords) return false;
  const char* p = line + e->pos;
  for (const char* c = line + e->scanned; *c; ++c)
    if (*c == '*' || *c == ';') return false;
  // Word by word; the end is seen here rather than by one more parse_word call (~130 cycles
  // on the AVR, on the path from a G0's newline to its jog).
  while (*skip_spaces(p) != 0) {
    if (parse_word(&p, &out->words, e->types) != Err::Ok) return false;
  }
  *result = Err::Ok;
  return true;
}

}  // namespace proto
}  // namespace redarm
