// The executor's junction between queued lines: the next line's start (FK of the pose it
// starts at, its first segment's IK), worked out while the line before runs, gives the same
// targets as worked out at the junction, and never outlives its queue slot. (That it puts
// the first jog on time is timed on the real ELF: test_timing.py.)
#include <gtest/gtest.h>
#include <string.h>

#include <vector>

#include "board/clock.h"
#include "board/native/fake_board.h"
#include "kinematics/kinematics.h"
#include "motion/executor.h"
#include "motion/queue.h"

namespace {

using namespace redarm;

struct Jog {
  uint32_t at_us;
  float rad[4];
};

class RecordingSink : public motion::JointSink {
 public:
  std::vector<Jog> jogs;
  proto::Err move(const float joint_rad[4], float) override {
    Jog j;
    j.at_us = board::micros_now();
    memcpy(j.rad, joint_rad, sizeof(j.rad));
    jogs.push_back(j);
    return proto::Err::Ok;
  }
  void stop() override {}
};

motion::Block line_to(float x_mm, float y_mm, float ms, kin::SolutionType type) {
  motion::Block b;
  memset(&b, 0, sizeof(b));
  b.kind = motion::BlockKind::Line;
  b.type = (uint8_t)type;
  b.duration_ms = ms;
  b.a[0] = x_mm;
  b.a[1] = y_mm;
  return b;
}

// An executor on a recording sink, at a pose, on a fresh board clock.
struct Rig {
  RecordingSink sink;
  motion::Executor ex;
  motion::Queue q;
  explicit Rig(const motion::PlanPose& at) {
    fake::reset_all();
    ex.set_sink(&sink);
    ex.reset(at);
  }
  void passes(int n) {  // 100 us apart
    for (int i = 0; i < n; ++i) {
      ex.update(board::micros_now(), &q);
      fake::advance_us(100);
    }
  }
  void run_idle() {  // until idle with nothing queued
    for (int i = 0; i < 100000 && (ex.active() || !q.empty()); ++i) passes(1);
  }
};

struct Start {
  motion::PlanPose pose;
  kin::SolutionType type;
};

Start start_pose() {
  Start s;
  memset(&s.pose, 0, sizeof(s.pose));
  const kin::Joints q = {{0.3f, 0.9f, -0.6f, 0.0f}};
  s.pose.q = q;
  s.type = kin::classify(q);
  return s;
}

TEST(ExecutorJunction, NextLineStartsOnTimeWithTheSameTargets) {
  const Start s = start_pose();
  const kin::Pose p0 = kin::forward(kin::default_arm(), s.pose.q);
  const motion::Block l1 = line_to(p0.x_mm + 12.0f, p0.y_mm + 9.0f, 157.0f, s.type);
  const motion::Block l2 = line_to(p0.x_mm + 20.0f, p0.y_mm - 4.0f, 123.0f, s.type);

  // Back to back: the second line is prepared while the first runs.
  Rig back(s.pose);
  ASSERT_TRUE(back.q.push(l1));
  ASSERT_TRUE(back.q.push(l2));
  back.run_idle();
  const std::vector<Jog>& a = back.sink.jogs;
  // The same lines one at a time from idle: nothing prepared.
  Rig apart(s.pose);
  ASSERT_TRUE(apart.q.push(l1));
  apart.run_idle();
  const size_t first_line_jogs = apart.sink.jogs.size();
  ASSERT_TRUE(apart.q.push(l2));
  apart.run_idle();
  const std::vector<Jog>& b = apart.sink.jogs;

  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(first_line_jogs, 10u);
  for (size_t i = 0; i < a.size(); ++i) {
    for (int j = 0; j < 4; ++j) ASSERT_EQ(a[i].rad[j], b[i].rad[j]) << i << " " << j;
  }
}

TEST(ExecutorJunction, ALineInAPreparedSlotAfterAStopIsWorkedOutAfresh) {
  const Start s = start_pose();
  const kin::Pose p0 = kin::forward(kin::default_arm(), s.pose.q);
  Rig r(s.pose);
  ASSERT_TRUE(r.q.push(line_to(p0.x_mm + 12.0f, p0.y_mm + 9.0f, 60.0f, s.type)));
  ASSERT_TRUE(r.q.push(line_to(p0.x_mm + 20.0f, p0.y_mm - 4.0f, 60.0f, s.type)));
  // Run past the first line's last segment (prepared then), stop, and queue another line in
  // the same slot: it must be worked out afresh, from where the arm stopped.
  r.passes(550);
  r.ex.stop(&r.q);
  const motion::PlanPose here = r.ex.now();
  r.ex.reset(here);
  const kin::Pose ph = kin::forward(kin::default_arm(), here.q);
  // A dwell first, so that the new line lands in the slot the old second line had.
  motion::Block dwell;
  memset(&dwell, 0, sizeof(dwell));
  dwell.kind = motion::BlockKind::Dwell;
  dwell.duration_ms = 20.0f;
  ASSERT_TRUE(r.q.push(dwell));
  const float tx = ph.x_mm - 10.0f, ty = ph.y_mm + 5.0f;
  ASSERT_TRUE(r.q.push(line_to(tx, ty, 60.0f, kin::classify(here.q))));
  const size_t before = r.sink.jogs.size();
  r.run_idle();
  ASSERT_GT(r.sink.jogs.size(), before + 2);
  // Every jog of it lies on the line from where the arm stopped (segment k of n at k / n).
  const size_t n = r.sink.jogs.size() - before;
  for (size_t k = 1; k <= n; ++k) {
    kin::Joints qk;
    memcpy(qk.rad, r.sink.jogs[before + k - 1].rad, sizeof(qk.rad));
    const kin::Pose pk = kin::forward(kin::default_arm(), qk);
    const float s = (float)k / n;
    EXPECT_NEAR(pk.x_mm, ph.x_mm + (tx - ph.x_mm) * s, 0.05f) << k;
    EXPECT_NEAR(pk.y_mm, ph.y_mm + (ty - ph.y_mm) * s, 0.05f) << k;
  }
}

}  // namespace
