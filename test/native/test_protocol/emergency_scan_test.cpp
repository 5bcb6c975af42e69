// The M112 scanner of the receive interrupt: which byte streams stop the arm, and at which byte.
#include <gtest/gtest.h>

#include <string>

#include "protocol/emergency_scan.h"

namespace {

// The offsets of the bytes at which feed() said M112.
std::string hits(const std::string& bytes) {
  redarm::proto::EmergencyScan s = {};
  std::string at;
  for (size_t i = 0; i < bytes.size(); ++i) {
    if (s.feed((uint8_t)bytes[i])) at += std::to_string(i) + ",";
  }
  return at;
}

struct Case {
  const char* bytes;
  const char* hits;  // the offsets at which feed() says M112
};

// Plain and numbered lines stop at the byte after "M112"; lookalikes and other commands do
// not; noise or a line cut short ends at its newline, and the next line is scanned afresh.
const Case kCases[] = {
    {"M112\n", "4,"},          {"m112\r\n", "4,"},          {"  M112 ; now\n", "6,"},
    {"N12 M112*33\n", "8,"},   {"G4 P3000\nG4 P3000\nM112\n", "22,"},
    {"M112\nM112\n", "4,9,"},  {"M1120\n", ""},             {"M112X\n", ""},
    {"M11 2\n", ""},           {"G1 M112\n", ""},           {"G4 P1 ; M112\n", ""},
    {"(M112)\n", ""},          {"N1x M112\n", ""},
    {"M112\t\n", ""},  // a tab is a bad character: the line is refused
    {"M11\x01" "2\n", ""},  // a damaged byte
    {"\xff\xfe garbage\nM112\n", "15,"}, {"M11\nM112\n", "8,"},
};

TEST(EmergencyScan, StopsAtTheByteAfterM112AndOnlyThere) {
  for (const Case& c : kCases) EXPECT_EQ(hits(c.bytes), c.hits) << c.bytes;
}

}  // namespace
