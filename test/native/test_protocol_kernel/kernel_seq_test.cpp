// Stored sequences on the whole kernel, with the EEPROM's real write time (3.4 ms a byte):
// clearing one sequence must not hold the loop (real-time bytes, the bus, motion).
#include <stdlib.h>

#include <string>

#include "board/native/fake_board.h"
#include "kernel_sim.h"

using ktest::KernelSim;

namespace {

uint32_t m122_value(KernelSim& k, const char* key) {
  const std::string out = k.send("M122");
  const size_t at = out.find(key);
  return at == std::string::npos ? 0xFFFFFFFFu : (uint32_t)strtoul(out.c_str() + at + strlen(key), nullptr, 10);
}

}  // namespace

TEST(KernelSeq, ClearingOneSequenceKeepsTheLoopRunning) {
  KernelSim k;
  ASSERT_EQ(KernelSim::reply(k.send("M17")), "ok");
  for (int i = 0; i < 40; ++i) {  // two sequences, interleaved: the clear has to move points
    ASSERT_EQ(KernelSim::reply(k.send("G0 A" + std::to_string(i) + " B" + std::to_string(-i))), "ok");
    ASSERT_EQ(KernelSim::reply(k.send("M400")), "ok");
    ASSERT_EQ(KernelSim::reply(k.send("M2410 S" + std::to_string(i % 2))).compare(0, 2, "ok"), 0);
  }
  redarm::fake::set_eeprom_write_us(3400);
  m122_value(k, "loop_max_us:");  // M122 restarts the longest-pass measurement
  redarm::fake::inject(ktest::kPortUsb, "M2413 S0\n");
  k.run_ms(30);
  k.take(ktest::kPortUsb);
  redarm::fake::inject(ktest::kPortUsb, "?");
  k.tick(100);
  k.tick(100);
  const std::string status = k.take(ktest::kPortUsb);
  EXPECT_NE(status.find("@status"), std::string::npos) << status;  // answered at once
  EXPECT_EQ(status.find("ok"), std::string::npos) << "the clear was already done: " << status;
  std::string got;
  for (int i = 0; i < 200000 && !KernelSim::final_reply(got); ++i) {
    k.tick(100);
    got += k.take(ktest::kPortUsb);
  }
  EXPECT_EQ(KernelSim::reply(got), "ok") << got;
  const uint32_t loop_max = m122_value(k, "loop_max_us:");
  EXPECT_LT(loop_max, 10000u);  // was the whole compaction in one pass (about a second here)
  const std::string list = k.send("M2411");
  EXPECT_NE(list.find("seq S:0 points:0"), std::string::npos) << list;
  EXPECT_NE(list.find("seq S:1 points:20"), std::string::npos) << list;
}

// M2412 plans a linear point on two passes (its FK, then the line) while the points before
// it run: each point is queued once and in order, and the playback ends on the last one.
TEST(KernelSeq, PlaybackQueuesEachLinearPointOnceWhileTheArmMoves) {
  KernelSim k;
  ASSERT_EQ(KernelSim::reply(k.send("M17")), "ok");
  ASSERT_EQ(KernelSim::reply(k.send("M2413")), "ok");
  const char* poses[] = {"G0 A-60 B50 C70 D0", "G0 A10 B30 C20 D-20", "G0 A-60 B40 C80 D10"};
  for (const char* pose : poses) {
    ASSERT_EQ(KernelSim::reply(k.send(pose)), "ok");
    ASSERT_EQ(KernelSim::reply(k.send("M2410 S4 L1")).compare(0, 2, "ok"), 0);
  }
  const uint32_t done_before = redarm::app::kernel().exec.blocks_done();
  ASSERT_EQ(KernelSim::reply(k.send("M2412 S4 L2")), "ok");
  ASSERT_EQ(KernelSim::reply(k.send("M400", ktest::kPortUsb, 60000)), "ok");
  EXPECT_EQ(redarm::app::kernel().exec.blocks_done() - done_before, 6u);
  // Joint by joint: the lines keep link 3 at 60 deg (A+B+C) as the points have it.
  const float want[] = {-60, 40, 80, 10};
  for (int j = 0; j < 4; ++j) EXPECT_NEAR(k.servo_deg(j + 1), want[j], 0.5f) << j;
}
