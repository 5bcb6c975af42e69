// Line assembly and G-code parsing: framing, checksums, words, and every malformed form.
#include <gtest/gtest.h>

#include <string.h>

#include <cmath>
#include <string>

#include "protocol/early_parse.h"
#include "protocol/gcode.h"
#include "protocol/line_assembler.h"

using redarm::proto::Err;
using redarm::proto::LineAssembler;
using redarm::proto::ParsedLine;

namespace {

std::string feed_all(LineAssembler& a, const std::string& bytes, LineAssembler::Event* last) {
  *last = LineAssembler::kNone;
  for (char c : bytes) {
    LineAssembler::Event e = a.feed((uint8_t)c);
    if (e != LineAssembler::kNone) *last = e;
  }
  return a.text();
}

Err parse(const char* text, ParsedLine* out) {
  static char buf[200];
  strcpy(buf, text);
  return redarm::proto::parse_line(buf, out, [](char l, uint16_t n) -> uint32_t {
    return (l == 'M' && n == 2300) || (l == 'G' && n == 0) ? (1u << ('T' - 'A')) : 0;
  });
}

}  // namespace

TEST(LineAssembler, EndsOnNewlineCrOrCrLfOnce) {
  LineAssembler a;
  int lines = 0;
  for (char c : std::string("M115\r\nM114\nM400\r")) {
    if (a.feed((uint8_t)c) == LineAssembler::kLine) ++lines;
  }
  EXPECT_EQ(lines, 3);
}

TEST(LineAssembler, OverlongLineIsOneErrorAtItsEnd) {
  LineAssembler a;
  std::string long_line(300, 'X');
  int events = 0;
  LineAssembler::Event last = LineAssembler::kNone;
  for (char c : long_line + "\n") {
    LineAssembler::Event e = a.feed((uint8_t)c);
    if (e != LineAssembler::kNone) {
      ++events;
      last = e;
    }
  }
  EXPECT_EQ(events, 1);
  EXPECT_EQ(last, LineAssembler::kTooLong);
  LineAssembler::Event e;
  EXPECT_EQ(feed_all(a, "M115\n", &e), "M115");
  EXPECT_EQ(e, LineAssembler::kLine);
}

TEST(LineAssembler, LineOfExactlyLineMaxIsAccepted) {
  LineAssembler a;
  LineAssembler::Event e;
  feed_all(a, std::string(REDARM_LINE_MAX, 'A') + "\n", &e);
  EXPECT_EQ(e, LineAssembler::kLine);
  feed_all(a, std::string(REDARM_LINE_MAX + 1, 'A') + "\n", &e);
  EXPECT_EQ(e, LineAssembler::kTooLong);
}

TEST(LineAssembler, BinaryNoiseIsBadCharacterOncePerLine) {
  LineAssembler a;
  std::string noise;
  for (int i = 0; i < 50; ++i) noise.push_back((char)(0x80 + i));
  LineAssembler::Event e;
  feed_all(a, noise + "M115\n", &e);
  EXPECT_EQ(e, LineAssembler::kBadChar);
  feed_all(a, "M115\n", &e);
  EXPECT_EQ(e, LineAssembler::kLine);
}

TEST(LineAssembler, OverflowMarksTheLine) {
  LineAssembler a;
  a.feed('G');
  a.mark_overflow();
  LineAssembler::Event e;
  feed_all(a, "0 X1\n", &e);
  EXPECT_EQ(e, LineAssembler::kOverflow);
}

TEST(Parser, CodeAndWords) {
  ParsedLine p;
  ASSERT_EQ(parse("g0 x200.5 Y-10 z3", &p), Err::Ok);
  EXPECT_EQ(p.letter, 'G');
  EXPECT_EQ(p.number, 0);
  EXPECT_FLOAT_EQ(p.words.get('X'), 200.5f);
  EXPECT_FLOAT_EQ(p.words.get('Y'), -10.0f);
  EXPECT_TRUE(p.words.has('Z'));
  EXPECT_FALSE(p.words.has('R'));
}

TEST(Parser, NoSpacesAndComments) {
  ParsedLine p;
  ASSERT_EQ(parse("G1X10Y20F3000 ; a comment", &p), Err::Ok);
  EXPECT_FLOAT_EQ(p.words.get('F'), 3000.0f);
  ASSERT_EQ(parse("; only a comment", &p), Err::Ok);
  EXPECT_EQ(p.letter, 0);
  ASSERT_EQ(parse("", &p), Err::Ok);
  EXPECT_EQ(p.letter, 0);
}

TEST(Parser, NumberedLineChecksum) {
  // Marlin's checksum: XOR of every byte before '*'.
  const char* body = "N7 G0 X1";
  uint8_t cs = redarm::proto::xor_checksum(body, body + strlen(body));
  std::string good = std::string(body) + "*" + std::to_string(cs);
  ParsedLine p;
  ASSERT_EQ(parse(good.c_str(), &p), Err::Ok);
  EXPECT_TRUE(p.numbered);
  EXPECT_EQ(p.line_number, 7u);
  EXPECT_TRUE(p.has_checksum);
  EXPECT_TRUE(p.checksum_ok);
  std::string bad = std::string(body) + "*" + std::to_string((cs + 1) & 0xFF);
  parse(bad.c_str(), &p);
  EXPECT_TRUE(p.has_checksum);
  EXPECT_FALSE(p.checksum_ok);
  parse("N7 G0 X1*zz", &p);  // a damaged checksum is a checksum error, not syntax
  EXPECT_TRUE(p.has_checksum);
  EXPECT_FALSE(p.checksum_ok);
}

TEST(Parser, TypeWords) {
  ParsedLine p;
  ASSERT_EQ(parse("M2300 Tll", &p), Err::Ok);
  EXPECT_EQ((int)p.words.get('T'), redarm::proto::kTypeLL);
  ASSERT_EQ(parse("G0 X200 Y0 TRL", &p), Err::Ok);
  EXPECT_EQ((int)p.words.get('T'), redarm::proto::kTypeRL);
  EXPECT_EQ(parse("M2300 TXY", &p), Err::bad_value);
  ASSERT_EQ(parse("M2300 TKEEP", &p), Err::Ok);
  EXPECT_EQ((int)p.words.get('T'), redarm::proto::kTypeKeep);
}

TEST(Parser, MalformedLines) {
  ParsedLine p;
  EXPECT_EQ(parse("X10", &p), Err::unknown_command);
  EXPECT_EQ(parse("G", &p), Err::syntax);
  EXPECT_EQ(parse("G0 X", &p), Err::syntax);
  EXPECT_EQ(parse("G0 X1.2.3", &p), Err::syntax);
  EXPECT_EQ(parse("G0 Xnan", &p), Err::syntax);
  EXPECT_EQ(parse("G0 Xinf", &p), Err::syntax);
  EXPECT_EQ(parse("G0 X1 X2", &p), Err::duplicate_word);
  // No exponents: "X1e9" is X1 and a word E9, which the command table then refuses.
  ASSERT_EQ(parse("G0 X1e9", &p), Err::Ok);
  EXPECT_TRUE(p.words.has('E'));
  EXPECT_EQ(parse("G0 X99999999999", &p), Err::bad_value);
  EXPECT_EQ(parse("G1.5", &p), Err::syntax);
  EXPECT_EQ(parse("G0 (comment)", &p), Err::syntax);
  EXPECT_EQ(parse("G0 #", &p), Err::syntax);
}

TEST(Parser, NumbersAreExact) {
  ParsedLine p;
  ASSERT_EQ(parse("G0 X0.001 Y-0.5 Z+3 A.25", &p), Err::Ok);
  EXPECT_FLOAT_EQ(p.words.get('X'), 0.001f);
  EXPECT_FLOAT_EQ(p.words.get('Y'), -0.5f);
  EXPECT_FLOAT_EQ(p.words.get('Z'), 3.0f);
  EXPECT_FLOAT_EQ(p.words.get('A'), 0.25f);
}

// Decimals are the nearest float to what was written (one rounding, as strtof), magnitudes
// are checked on the digits, and an absent letter reads 0 (values are not cleared per line).
TEST(Parser, DecimalsRoundOnceAndMagnitudesAreChecked) {
  ParsedLine L;
  ASSERT_EQ(parse("G1 X123.456 Y-45.678 Z3.14159 R0.123456", &L), Err::Ok);
  EXPECT_EQ(L.words.get('X'), 123.456f);
  EXPECT_EQ(L.words.get('Y'), -45.678f);
  EXPECT_EQ(L.words.get('Z'), 3.14159f);
  EXPECT_EQ(L.words.get('R'), 0.123456f);
  ASSERT_EQ(parse("G0 A10000000 B-10000000.0", &L), Err::Ok);
  EXPECT_EQ(L.words.get('A'), 1.0e7f);
  EXPECT_EQ(parse("G0 A10000000.5", &L), Err::bad_value);
  EXPECT_EQ(parse("G0 A-10000001", &L), Err::bad_value);
  EXPECT_EQ(parse("G0 A1234567890123", &L), Err::bad_value);
  ASSERT_EQ(parse("G0 A5 B6", &L), Err::Ok);
  ASSERT_EQ(parse("G0 C7", &L), Err::Ok);  // same ParsedLine: A and B are gone
  EXPECT_FALSE(L.words.has('A'));
  EXPECT_EQ(L.words.get('A'), 0.0f);
  EXPECT_EQ(L.words.get('C'), 7.0f);
}

// Zeros after the point before the first digit that counts, past 9 places: 10^n overflowed
// 32 bits ("A0.0500000000" read 0.35; 32 zeros then a 1 read inf, which hung the planner).
TEST(Parser, ManyPlacesAfterThePointStayExactAndFinite) {
  ParsedLine L;
  ASSERT_EQ(parse("G0 A0.0500000000 B0.0000099999999 C-0.00000000001", &L), Err::Ok);
  EXPECT_FLOAT_EQ(L.words.get('A'), 0.05f);
  EXPECT_FLOAT_EQ(L.words.get('B'), 0.0000099999999f);
  EXPECT_FLOAT_EQ(L.words.get('C'), -1.0e-11f);
  const std::string zeros(40, '0');
  ASSERT_EQ(parse(("G0 A0." + zeros + " B0." + zeros + "1").c_str(), &L), Err::Ok);
  EXPECT_EQ(L.words.get('A'), 0.0f);
  EXPECT_TRUE(std::isfinite(L.words.get('B')));
  EXPECT_LT(L.words.get('B'), 1.0e-30f);
}

// Parsing while the line arrives (each word at the space after it) gives exactly what
// parse_line gives on the whole line: the same code, words, values and error.
TEST(Parser, EarlyParseMatchesTheWholeLineParse) {
  const char* lines[] = {
      "G0 A20 B-30 C10 D0", "G0  A 20   B-30 ", "g1 x1.5 y-2.25 f3000", "G0 T RR X10 Y5",
      "G0 T rr", "G0 A1 A2", "G0 A1.2.3 B1", "G0 X", "G0 X ", "N5 G0 X1*12", "G0 X1 ; c",
      "G1.0 X1", "G0 A20B30", "G0 A- B1", "M115", "M115 ", "G0 Q1e5", "G0 A10000001 B1",
      "G0 #", "X1 Y2", "G0\tA1\tB2", "G0 T ANY X1", "G0 A1 *", "  G0 A5", "G0 T X1"};
  for (const char* text : lines) {
    LineAssembler a;
    redarm::proto::EarlyParse early;
    redarm::proto::early_reset(&early);
    ParsedLine got;
    memset(&got, 0x5A, sizeof(got));  // no value survives from before
    auto types = [](char l, uint16_t n) -> uint32_t {
      return (l == 'M' && n == 2300) || (l == 'G' && n == 0) ? (1u << ('T' - 'A')) : 0;
    };
    LineAssembler::Event ev = LineAssembler::kNone;
    for (const char* c = text; *c; ++c) {
      ev = a.feed((uint8_t)*c);
      if (*c == ' ' || *c == '\t') redarm::proto::early_advance(&early, &got, a.partial(), types);
    }
    ev = a.feed('\n');
    ASSERT_EQ(ev, LineAssembler::kLine) << text;
    ParsedLine whole;
    const Err e_whole = parse(a.text(), &whole);  // what the kernel parsed before (tabs are spaces)
    Err e_early;
    const bool early_done = redarm::proto::early_finish(&early, &got, a.text(), &e_early);
    if (strcmp(text, "G0 A20 B-30 C10 D0") == 0 || strcmp(text, "g1 x1.5 y-2.25 f3000") == 0) {
      EXPECT_TRUE(early_done) << text;  // the plain lines really take the early path
    }
    if (!early_done) {
      static char buf[200];
      strcpy(buf, a.text());
      e_early = redarm::proto::parse_line(buf, &got, types);
    }
    EXPECT_EQ(e_early, e_whole) << text;
    if (e_whole != Err::Ok) continue;
    EXPECT_EQ(got.letter, whole.letter) << text;
    EXPECT_EQ(got.number, whole.number) << text;
    EXPECT_EQ(got.numbered, whole.numbered) << text;
    EXPECT_EQ(got.has_checksum, whole.has_checksum) << text;
    EXPECT_EQ(got.words.present, whole.words.present) << text;
    for (char l = 'A'; l <= 'Z'; ++l) EXPECT_EQ(got.words.get(l), whole.words.get(l)) << text << " " << l;
  }
}
