// Mega line assembly, escaping, browser frame rules and the UART TX queue.
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "core/frame_rules.h"
#include "core/line_assembler.h"
#include "core/tx_queue.h"
#include "fakes.h"

using namespace redarm::d1;

TEST(D1Assembler, LinesWithoutCrAndCutAt256) {
  MegaLineAssembler a;
  std::string got;
  for (char c : std::string("ok\r\n@status state:idle\n")) {
    if (a.feed((uint8_t)c) == MegaLineAssembler::kLine) {
      got += std::string((const char*)a.line(), a.length()) + "|";
    }
  }
  EXPECT_EQ(got, "ok|@status state:idle|");
  int cuts = 0, lines = 0;
  for (int i = 0; i < 600; i++) {
    auto e = a.feed('x');
    cuts += e == MegaLineAssembler::kCut;
    if (e == MegaLineAssembler::kCut) {
      EXPECT_EQ(a.length(), kMegaLineCut);
    }
  }
  lines += a.feed('\n') == MegaLineAssembler::kLine;
  EXPECT_EQ(cuts, 1);  // the rest up to '\n' is discarded
  EXPECT_EQ(lines, 0);
  EXPECT_EQ(a.feed('o'), MegaLineAssembler::kNone);
  EXPECT_EQ(a.feed('k'), MegaLineAssembler::kNone);
  EXPECT_EQ(a.feed('\n'), MegaLineAssembler::kLine);
  EXPECT_EQ(std::string((const char*)a.line(), a.length()), "ok");
}

TEST(D1Assembler, BinaryNoiseNeverOverflowsAndIsCounted) {
  MegaLineAssembler a;
  std::mt19937 rng(7);
  size_t longest = 0;
  for (int i = 0; i < 200000; i++) {
    auto e = a.feed((uint8_t)rng());
    if (e != MegaLineAssembler::kNone && a.length() > longest) longest = a.length();
  }
  EXPECT_LE(longest, kMegaLineCut);
  EXPECT_GT(a.noise(), 100000u);
}

TEST(D1Assembler, EscapeMatchesTheBridge) {
  char out[8];
  EXPECT_EQ(std::string(out, escape_byte('a', out)), "a");
  EXPECT_EQ(std::string(out, escape_byte('\\', out)), "\\\\");
  EXPECT_EQ(std::string(out, escape_byte(0x00, out)), "\\x00");
  EXPECT_EQ(std::string(out, escape_byte(0xFE, out)), "\\xFE");
  EXPECT_EQ(std::string(out, escape_byte('\t', out)), "\\x09");
}

static FrameCheck cf(const std::string& s) { return classify_frame(s.data(), s.size(), kLineMax); }

TEST(D1Frames, Classification) {
  EXPECT_EQ(cf("!").kind, FrameKind::kStop);
  EXPECT_EQ(cf("?").kind, FrameKind::kStatus);
  EXPECT_EQ(cf("{\"type\":\"ping\"}").kind, FrameKind::kControl);
  EXPECT_EQ(cf("").kind, FrameKind::kIgnore);
  EXPECT_EQ(cf("   ").kind, FrameKind::kIgnore);
  FrameCheck f = cf("G0 X1\r\n");
  EXPECT_EQ(f.kind, FrameKind::kLine);
  EXPECT_EQ(f.line_len, 5u);
  EXPECT_EQ(cf("G0 X1\n").line_len, 5u);
  EXPECT_EQ(cf("G0\nX1").reject, Reject::kMultiLine);
  EXPECT_EQ(cf("G0\rX1").reject, Reject::kMultiLine);
  EXPECT_EQ(cf("G0 \x01").reject, Reject::kNotAscii);
  EXPECT_EQ(cf("G0 \xC3\xA9").reject, Reject::kNotAscii);
  EXPECT_EQ(cf(std::string(kLineMax - 1, 'a')).kind, FrameKind::kLine);
  EXPECT_EQ(cf(std::string(kLineMax, 'a')).reject, Reject::kTooLong);
  EXPECT_STREQ(reject_code(Reject::kQueueFull), "queue_full");
}

TEST(D1TxQueue, WholeLinesOrNothingAndRealtimeOvertakes) {
  TxQueue q;
  d1test::FakeUart u;
  std::string line(90, 'a');
  int pushed = 0;
  while (q.push_line(line.data(), line.size())) pushed++;
  EXPECT_EQ(pushed, (int)(kTxQueueBytes / 91));
  u.room = 10;
  q.drain(u);
  EXPECT_EQ(u.out, std::string(10, 'a'));
  q.push_realtime('?');
  q.push_realtime('!');  // drops every queued line except the rest of the started one
  u.room = 4096;
  q.drain(u);
  EXPECT_EQ(u.out, std::string(10, 'a') + "!?" + std::string(80, 'a') + "\n");
  EXPECT_EQ(q.used(), 0u);
  EXPECT_FALSE(q.mid_line());
}

TEST(D1TxQueue, WrapsAroundAndNeverBlocks) {
  TxQueue q;
  d1test::FakeUart u;
  std::string expect;
  for (int i = 0; i < 500; i++) {
    std::string l = "G1 X" + std::to_string(i);
    if (q.push_line(l.data(), l.size())) expect += l + "\n";
    u.room = 7;  // a slow UART: 7 bytes per loop
    q.drain(u);
  }
  for (int i = 0; i < 2000 && q.used(); i++) { u.room = 7; q.drain(u); }
  EXPECT_EQ(u.out, expect);
  u.room = 0;
  q.drain(u);  // a full UART FIFO: returns at once
}
