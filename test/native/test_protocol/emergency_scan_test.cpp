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

TEST(EmergencyScan, PlainAndNumberedLinesStopAtTheByteAfterM112) {
  EXPECT_EQ(hits("M112\n"), "4,");
  EXPECT_EQ(hits("m112\r\n"), "4,");
  EXPECT_EQ(hits("  M112 ; now\n"), "6,");
  EXPECT_EQ(hits("N12 M112*33\n"), "8,");
  EXPECT_EQ(hits("G4 P3000\nG4 P3000\nM112\n"), "22,");
  EXPECT_EQ(hits("M112\nM112\n"), "4,9,");
}

TEST(EmergencyScan, LookalikesAndOtherCommandsDoNot) {
  EXPECT_EQ(hits("M1120\n"), "");
  EXPECT_EQ(hits("M112X\n"), "");
  EXPECT_EQ(hits("M11 2\n"), "");
  EXPECT_EQ(hits("G1 M112\n"), "");
  EXPECT_EQ(hits("G4 P1 ; M112\n"), "");
  EXPECT_EQ(hits("(M112)\n"), "");
  EXPECT_EQ(hits("N1x M112\n"), "");
  EXPECT_EQ(hits("M112\t\n"), "");  // a tab is a bad character: the line is refused
  EXPECT_EQ(hits("M11\x01" "2\n"), "");  // a damaged byte
}

TEST(EmergencyScan, ALineCutShortStartsAfresh) {
  // Noise without a newline, then a newline: the next line is scanned from its start.
  EXPECT_EQ(hits("\xff\xfe garbage\nM112\n"), "15,");
  EXPECT_EQ(hits("M11\nM112\n"), "8,");
}

}  // namespace
