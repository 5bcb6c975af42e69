// The planner's check of a G1's path point by point: a line the executor would have to stop
// mid-way is refused before it starts, nothing queued; the check gives way to a stop.
#include <gtest/gtest.h>
#include <math.h>
#include <string.h>

#include "g1_rig.h"

namespace {

using namespace redarm;

class NullSink : public motion::JointSink {
 public:
  proto::Err move(const float*, float) override { return proto::Err::Ok; }
  void stop() override {}
};

// G1 from joints q0 to (x, y) at 100 mm/s, within 300 deg/s a joint.
g1rig::Result run_g1(const kin::Joints& q0, float x_mm, float y_mm) {
  NullSink sink;
  return g1rig::run_g1(q0, x_mm, y_mm, 6000, g1rig::joint_limits(300), true, &sink);
}

TEST(PlannerLineCheck, ALineTheExecutorWouldStopMidWayIsRefusedBeforeItStarts) {
  // Random lines that the planner's four checks passed and the executor stopped mid-way
  // (two configuration jumps, one point of another type only), before this check.
  struct Case {
    kin::Joints q0;
    float x_mm, y_mm;
    proto::Err want;
  } cases[] = {
      {{{-0.1873236f, -0.7270064f, 0.0750092f, 0}}, 58.4251f, -256.6240f,
       proto::Err::configuration_jump},
      {{{-1.1468256f, 0.8306936f, -1.2956897f, 0}}, 272.5352f, -15.2456f, proto::Err::wrong_type},
      {{{-0.2284257f, 1.3203365f, -1.5469103f, 0}}, 166.0066f, 266.6531f,
       proto::Err::configuration_jump},
  };
  for (const Case& c : cases) {
    const g1rig::Result r = run_g1(c.q0, c.x_mm, c.y_mm);
    EXPECT_EQ(r.planned, c.want) << c.x_mm;
    EXPECT_TRUE(r.queue_empty);
    for (int j = 0; j < 4; ++j) EXPECT_EQ(r.planned_q.rad[j], c.q0.rad[j]);  // nothing changed
  }
}

TEST(PlannerLineCheck, RandomLinesThatArePlannedRunToTheirEnd) {
  const kin::ArmModel& arm = kin::default_arm();
  uint32_t g = 7;
  auto uniform = [&g]() {
    g = g * 1664525u + 1013904223u;
    return (float)(g >> 8) / 16777216.0f;
  };
  int planned = 0, stopped = 0;
  for (int l = 0; l < 1000; ++l) {
    kin::Joints q0 = {{0, 0, 0, 0}}, q1 = {{0, 0, 0, 0}};
    for (int i = 0; i < 3; ++i) q0.rad[i] = arm.min_rad[i] + (arm.max_rad[i] - arm.min_rad[i]) * uniform();
    for (int i = 0; i < 3; ++i) q1.rad[i] = arm.min_rad[i] + (arm.max_rad[i] - arm.min_rad[i]) * uniform();
    const kin::Pose b = kin::forward(arm, q1);
    const g1rig::Result r = run_g1(q0, b.x_mm, b.y_mm);
    if (r.planned != proto::Err::Ok) {
      EXPECT_TRUE(r.queue_empty);
      continue;
    }
    ++planned;
    stopped += r.stopped != proto::Err::Ok;
  }
  printf("random lines: %d planned, %d stopped mid-way\n", planned, stopped);
  // Measured: 604 planned, none stopped; with the planner's four checks alone 635 and 35 of
  // the same lines (4 still stopped with the check before the selector kept the sliver along
  // theta3 = 0: FastLines.AStepAlongTheTypeBoundaryKeepsTheNearSliver).
  EXPECT_GT(planned, 550);
  EXPECT_LE(stopped, 3);
}

int g_polls = 0, g_stop_after = 0;
bool poll_counting() { return ++g_polls > g_stop_after; }

TEST(PlannerLineCheck, TheCheckPollsAsItGoesAndGivesWayToAStop) {
  const kin::Joints q0 = {{0.3f, 0.9f, -0.6f, 0.0f}};
  const kin::Pose p0 = kin::forward(kin::default_arm(), q0);
  g_polls = 0;
  g_stop_after = 1000000;
  kin::set_ik_abort_poll(poll_counting);
  const g1rig::Result ok = run_g1(q0, p0.x_mm, p0.y_mm - 100.0f);  // 100 mm: 100 points
  EXPECT_EQ(ok.planned, proto::Err::Ok);
  EXPECT_GE(g_polls, 25);  // every 4 points (about 0.3 ms on the AVR)
  g_polls = 0;
  g_stop_after = 12;  // a `!` half-way through the check
  const g1rig::Result stop = run_g1(q0, p0.x_mm, p0.y_mm - 100.0f);
  kin::set_ik_abort_poll(nullptr);
  EXPECT_EQ(stop.planned, proto::Err::aborted);
  EXPECT_TRUE(stop.queue_empty);
  for (int j = 0; j < 4; ++j) EXPECT_EQ(stop.planned_q.rad[j], q0.rad[j]);
}

}  // namespace
