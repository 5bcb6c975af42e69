// The executor's line segments: however the passes fall about a segment's time (1 us apart,
// so some land within a float's rounding of it), each goes out once, in order; and a line
// stops before a step that would jump to another configuration.
#include <gtest/gtest.h>
#include <math.h>
#include <string.h>

#include <algorithm>
#include <vector>

#include "board/clock.h"
#include "board/native/fake_board.h"
#include "kinematics/kinematics.h"
#include "motion/executor.h"
#include "motion/queue.h"

namespace {

using namespace redarm;

class CountingSink : public motion::JointSink {
 public:
  std::vector<std::vector<float>> jogs;
  proto::Err move(const float joint_rad[4], float) override {
    jogs.emplace_back(joint_rad, joint_rad + 4);
    return proto::Err::Ok;
  }
  void stop() override {}
};

// One line block from pose q0 to (x, y) over duration_ms on a fresh executor and clock,
// passes step_us apart until it ends: its jogs in *sink, and its runtime error (Ok if none).
proto::Err run_line(const kin::Joints& q0, float x_mm, float y_mm, float duration_ms,
                    uint32_t step_us, CountingSink* sink) {
  fake::reset_all();
  motion::Executor ex;
  motion::Queue q;
  motion::PlanPose at;
  memset(&at, 0, sizeof(at));
  at.q = q0;
  ex.set_sink(sink);
  ex.reset(at);
  motion::Block b;
  memset(&b, 0, sizeof(b));
  b.kind = motion::BlockKind::Line;
  b.type = (uint8_t)kin::classify(q0);
  b.duration_ms = duration_ms;
  b.a[0] = x_mm;
  b.a[1] = y_mm;
  EXPECT_TRUE(q.push(b));
  const uint32_t passes = (uint32_t)(duration_ms * 1000.0f * 1.5f) / step_us;
  for (uint32_t k = 0; k < passes && (ex.active() || !q.empty()); ++k) {
    ex.update(board::micros_now(), &q);
    fake::advance_us(step_us);
  }
  EXPECT_FALSE(ex.active());
  proto::Err e = proto::Err::Ok;
  uint8_t port = 0;
  ex.take_error(&e, &port);
  return e;
}

TEST(ExecutorSegments, EachSegmentGoesOutOnceWhereverThePassesFall) {
  const kin::Joints q0 = {{0.3f, 0.9f, -0.6f, 0.0f}};
  const kin::Pose p0 = kin::forward(kin::default_arm(), q0);
  int twice = 0;
  for (int i = 0; i < 40; ++i) {
    const float ms = 400.0f + 41.3f * i;  // 36 to 180 segments of about 11 ms
    CountingSink sink;
    ASSERT_EQ(run_line(q0, p0.x_mm + 15.0f, p0.y_mm + 10.0f, ms, 1, &sink), proto::Err::Ok);
    const uint16_t segs = (uint16_t)((ms + 11.2f - 1e-3f) / 11.2f);
    EXPECT_GE(sink.jogs.size(), segs) << ms;
    for (size_t k = 1; k < sink.jogs.size(); ++k) twice += sink.jogs[k] == sink.jogs[k - 1];
  }
  // Before the fix: 30 segments sent twice over these 40 lines (the longer the line, the more:
  // the float time's rounding grows with it), each with its IK again in a jog's time.
  EXPECT_EQ(twice, 0);
}

TEST(ExecutorSegments, ALineThatWouldJumpToAnotherConfigurationStopsBeforeTheJump) {
  // From this RL pose the line's end lies where the configuration's set of psi runs out near
  // its middle; the nearest RL solution beyond is another configuration, 1.17 rad away in one
  // segment (206 servo counts in one S_JOG on the virtual robot before this check).
  const kin::Joints q0 = {{0.60206f, 0.81694f, -1.11626f, 0.0f}};
  CountingSink sink;
  EXPECT_EQ(run_line(q0, 160.88f, 184.67f, 2000.0f, 50, &sink), proto::Err::configuration_jump);
  ASSERT_GT(sink.jogs.size(), 50u);  // measured: 118 of the line's 179 segments, then the stop
  EXPECT_LT(sink.jogs.size(), 170u);
  float step = 0;
  for (size_t k = 1; k < sink.jogs.size(); ++k) {
    for (int j = 0; j < 3; ++j) step = std::max(step, fabsf(sink.jogs[k][j] - sink.jogs[k - 1][j]));
  }
  EXPECT_LT(step, 0.05f);  // measured: 0.010 rad at most between two jogs
}

}  // namespace
