// A line's segments keep the joints' speed limits where the planner's 20 mm checks cannot
// see it (near a singular pose a short step of the tool turns a joint fast): random G1 lines
// through the planner and the executor, every jog's step within the limit over a period, and
// a jog still at least every period.
#include <gtest/gtest.h>
#include <math.h>
#include <string.h>

#include <vector>

#include "board/clock.h"
#include "g1_rig.h"

namespace {

using namespace redarm;

struct Jog {
  uint32_t at_us;
  float rad[4];
  float ms;
};

class RecordingSink : public motion::JointSink {
 public:
  std::vector<Jog> jogs;
  proto::Err move(const float joint_rad[4], float ms) override {
    Jog j = {board::micros_now(), {0, 0, 0, 0}, ms};
    memcpy(j.rad, joint_rad, sizeof(j.rad));
    jogs.push_back(j);
    return proto::Err::Ok;
  }
  void stop() override {}
};

motion::SpeedLimits limits(float deg_s) { return g1rig::joint_limits(deg_s); }

struct LineRun {
  bool planned;
  std::vector<Jog> jogs;
  float planned_ms;
  uint32_t paced;
};

// G1 from joints q0 to (x, y) at feed mm/min, planned and run (passes 50 us apart).
LineRun run_g1(const kin::Joints& q0, float x_mm, float y_mm, float feed, bool pace,
               const motion::SpeedLimits& lim) {
  RecordingSink sink;
  const g1rig::Result r = g1rig::run_g1(q0, x_mm, y_mm, feed, lim, pace, &sink);
  if (r.planned != proto::Err::Ok) return LineRun{false, {}, 0, 0};
  return LineRun{true, sink.jogs, r.planned_ms, r.paced};
}

// The fastest joint rate (deg/s) the jogs ask: each one's step from the one before over the
// period the servos take it in (one segment: every jog comes one segment after the last).
float fastest_deg_s(const kin::Joints& q0, const std::vector<Jog>& jogs) {
  float worst = 0;
  const float* prev = q0.rad;
  for (const Jog& j : jogs) {
    for (int i = 0; i < 3; ++i) worst = fmaxf(worst, fabsf(j.rad[i] - prev[i]) / (j.ms * 1e-3f));
    prev = j.rad;
  }
  return worst * 57.29578f;
}

TEST(ExecutorPacing, RandomLinesKeepTheJointSpeedLimitAndThePeriod) {
  const kin::ArmModel& arm = kin::default_arm();
  const motion::SpeedLimits lim = limits(300);
  uint32_t seed = 7;
  auto uni = [&seed]() {
    seed = seed * 1664525u + 1013904223u;
    return (float)(seed >> 8) / 16777216.0f;
  };
  int planned = 0, over_unpaced = 0, paced_lines = 0;
  float worst = 0, gap_ms = 0, longer = 0, off_mm = 0;
  for (int l = 0; l < 60; ++l) {
    kin::Joints q0, q1;
    for (int i = 0; i < 3; ++i) {
      q0.rad[i] = arm.min_rad[i] + (arm.max_rad[i] - arm.min_rad[i]) * uni();
      q1.rad[i] = arm.min_rad[i] + (arm.max_rad[i] - arm.min_rad[i]) * uni();
    }
    if (l % 4 == 0) q0.rad[0] = q0.rad[1] = q0.rad[2] = 0;  // the stretched home pose
    q0.rad[3] = q1.rad[3] = 0;
    const kin::Pose end = kin::forward(arm, q1);
    LineRun paced = run_g1(q0, end.x_mm, end.y_mm, 6000, true, lim);
    if (!paced.planned || paced.jogs.size() < 2) continue;
    ++planned;
    LineRun bare = run_g1(q0, end.x_mm, end.y_mm, 6000, false, lim);
    over_unpaced += fastest_deg_s(q0, bare.jogs) > 306;
    paced_lines += paced.paced > 0;
    worst = fmaxf(worst, fastest_deg_s(q0, paced.jogs));
    for (size_t k = 1; k < paced.jogs.size(); ++k)
      gap_ms = fmaxf(gap_ms, (paced.jogs[k].at_us - paced.jogs[k - 1].at_us) * 1e-3f);
    // How far the tool strays from the line at each jog (the pieces follow the joints)
    const kin::Pose a = kin::forward(arm, q0);
    const float ux = end.x_mm - a.x_mm, uy = end.y_mm - a.y_mm, len = hypotf(ux, uy);
    for (const Jog& j : paced.jogs) {
      kin::Joints q;
      memcpy(q.rad, j.rad, sizeof(q.rad));
      const kin::Pose p = kin::forward(arm, q);
      off_mm = fmaxf(off_mm, fabsf((p.x_mm - a.x_mm) * uy - (p.y_mm - a.y_mm) * ux) / len);
    }
    const float ran_ms = (paced.jogs.back().at_us - paced.jogs.front().at_us) * 1e-3f + 11.0f;
    longer = fmaxf(longer, ran_ms / paced.planned_ms);
  }
  ASSERT_GT(planned, 30);
  // Measured: 20 of 42 lines asked more than 306 deg/s of a joint unpaced (922 at most in
  // 174 such lines); paced, 298 at most, and no line over 1.07 times its planned time.
  EXPECT_GT(over_unpaced, 5);
  EXPECT_GE(paced_lines, over_unpaced);
  EXPECT_LE(worst, 300.5f);  // measured 299
  EXPECT_LE(gap_ms, 11.05f);  // a jog every segment (11 ms) all the same
  EXPECT_LT(longer, 1.6f);
  EXPECT_LT(off_mm, 0.2f);
  printf("%d lines: %d over 306 deg/s unpaced, %d paced; fastest joint %.0f deg/s, longest gap "
         "%.2f ms, at most %.2f times the planned time, %.3f mm off the line at most\n",
         planned, over_unpaced, paced_lines, worst, gap_ms, longer, off_mm);
}

TEST(ExecutorPacing, WithoutLimitsNothingIsPaced) {
  const kin::Joints q0 = {{0, 0, 0, 0}};
  motion::SpeedLimits lim = limits(300);
  LineRun r = run_g1(q0, 200, 120, 6000, false, lim);
  ASSERT_TRUE(r.planned);
  EXPECT_EQ(r.paced, 0u);
  EXPECT_GT(fastest_deg_s(q0, r.jogs), 306);  // the stretched start: this line needs pacing
  LineRun p = run_g1(q0, 200, 120, 6000, true, lim);
  EXPECT_GT(p.paced, 0u);
  EXPECT_LE(fastest_deg_s(q0, p.jogs), 300.5f);
  // The pieces lie on the joints' straight line between two points of the line: the tool
  // ends where it was sent.
  kin::Joints last;
  memcpy(last.rad, p.jogs.back().rad, sizeof(last.rad));
  const kin::Pose end = kin::forward(kin::default_arm(), last);
  EXPECT_NEAR(end.x_mm, 200, 0.05);
  EXPECT_NEAR(end.y_mm, 120, 0.05);
}

}  // namespace
