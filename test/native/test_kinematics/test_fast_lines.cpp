// The fixed-point selector as a G1 line calls it: short steps with only the line's type
// allowed, along joint limits, where falling back to the float selector stalls the line.
#include <gtest/gtest.h>
#include <stdio.h>
#include <string.h>

#include "kin_test_util.h"

using namespace kintest;

namespace {

float of_bits(uint32_t u) {
  float f;
  memcpy(&f, &u, 4);
  return f;
}

}  // namespace

TEST(FastLines, ASegmentInACornerOfTwoLimitsStaysOnTheFastPath) {
  // Two segments of a G1 line on the virtual robot (the kernel's floats, bit for bit): theta2
  // on its limit, theta3 near its own, where the feasible psi is a sliver narrower than the
  // coarse samples' margin. Each fell back to solve_nearest's global path: 88 ms on the AVR,
  // and two gaps of 177 ms between S_JOGs.
  const ArmModel& arm = default_arm();
  const uint32_t cases[][6] = {
      {3192105358u, 1070138186u, 1070073846u, 3217625051u, 1116183484u, 1119065825u},
      {3191781420u, 1070141347u, 1070074571u, 3217625051u, 1116119210u, 1119104779u}};
  for (const auto& c : cases) {
    const Joints prev = {{of_bits(c[0]), of_bits(c[1]), of_bits(c[2]), of_bits(c[3])}};
    const IkRequest req = {of_bits(c[4]), of_bits(c[5]), false, 0.0f,
                           type_bit(classify(prev))};
    const uint32_t before = fast_ik_stats().fallbacks;
    const IkResult got = solve_nearest_fast(arm, req, prev);
    EXPECT_EQ(fast_ik_stats().fallbacks, before);
    ASSERT_EQ(got.status, IkStatus::Ok);
    EXPECT_TRUE(within_limits(arm, got.q));
    EXPECT_EQ(got.type, classify(prev));
    EXPECT_LT(xy_error_mm(arm, got.q, req.x_mm, req.y_mm), 0.1f);
    const IkResult want = solve_nearest_global(arm, req, prev);
    ASSERT_EQ(want.status, IkStatus::Ok);
    // theta1..3 (theta4 is kept: the fast selector clamps it 3 binary angles inside)
    float moved_got = 0, moved_want = 0;
    for (int j = 0; j < 3; ++j) {
      moved_got += fabsf(got.q.rad[j] - prev.rad[j]);
      moved_want += fabsf(want.q.rad[j] - prev.rad[j]);
    }
    printf("corner: %.5f rad more than the exact selector\n", moved_got - moved_want);
    EXPECT_LT(moved_got, moved_want + 0.002f);  // measured: 0.00046 and 0.00111 rad more
  }
}

TEST(FastLines, AStepAlongTheTypeBoundaryKeepsTheNearSliver) {
  // Three steps of a random G1 (at 1.09, 0.8 and 0.55 mm spacing) sliding along theta3 = 0 in
  // RL with theta1 near its limit: the feasible psi is a sliver whose coarse sample has theta3
  // a hair on the wrong side of 0 when solved precisely. The selector took its type's far
  // branch instead (1.6 rad of motion, the line stopped with error 27); the least is 0.004.
  const ArmModel& arm = default_arm();
  const uint32_t cases[][5] = {
      {3217158587u, 1066303533u, 3122056164u, 1128239486u, 3278161673u},
      {3217123200u, 1066306750u, 3129621223u, 1128315956u, 3278094730u},
      {3217547039u, 1066240801u, 3116961755u, 1127517326u, 3278793865u}};
  for (const auto& c : cases) {
    const Joints prev = {{of_bits(c[0]), of_bits(c[1]), of_bits(c[2]), 0.0f}};
    const IkRequest req = {of_bits(c[3]), of_bits(c[4]), false, 0.0f, type_bit(SolutionType::RL)};
    const IkResult got = solve_nearest_fast(arm, req, prev);
    ASSERT_EQ(got.status, IkStatus::Ok);
    EXPECT_EQ(got.type, SolutionType::RL);
    const IkResult want = solve_nearest_global(arm, req, prev);
    ASSERT_EQ(want.status, IkStatus::Ok);
    EXPECT_LT(joint_distance(want.q, prev), 0.005f);
    EXPECT_LT(joint_distance(got.q, prev), joint_distance(want.q, prev) + 0.002f);  // 0.0037 got
    EXPECT_LT(xy_error_mm(arm, got.q, req.x_mm, req.y_mm), 0.1f);
  }
}

TEST(FastLines, LinesOfShortStepsRarelyLeaveTheFastPath) {
  // Straight lines of 0.5 mm steps between random poses, each step from the last answer with
  // its type alone. A line that leaves the type's workspace ends there (the kernel refuses
  // those lines before they start). Counted: steps the float selector had to answer.
  const ArmModel& arm = default_arm();
  Rng rng(41);
  int steps = 0, rescued = 0, far_off = 0;
  for (int l = 0; l < 1000; ++l) {
    Joints q = random_joints(arm, &rng);
    const Pose a = forward(arm, q), b = forward(arm, random_joints(arm, &rng));
    const TypeMask type = type_bit(classify(q));
    const int n = (int)(hypotf(b.x_mm - a.x_mm, b.y_mm - a.y_mm) / 0.5f) + 1;
    for (int k = 1; k <= n; ++k) {
      const float s = (float)k / n;
      const IkRequest req = {a.x_mm + (b.x_mm - a.x_mm) * s, a.y_mm + (b.y_mm - a.y_mm) * s,
                             false, 0.0f, type};
      const uint32_t before = fast_ik_stats().fallbacks;
      const IkResult r = solve_nearest_fast(arm, req, q);
      ++steps;
      if (r.status != IkStatus::Ok) break;
      rescued += fast_ik_stats().fallbacks != before;
      far_off += xy_error_mm(arm, r.q, req.x_mm, req.y_mm) > 0.1f || !within_limits(arm, r.q);
      q = r.q;
    }
  }
  printf("lines: %d steps, %d answered by the float selector\n", steps, rescued);
  EXPECT_GT(steps, 300000);
  EXPECT_EQ(far_off, 0);
  // Measured: 274 of 366,365 (1,235 before close_in, the precise solves about the sliver
  // search's least violation, about coarse answers the precise solve refuses and about the
  // held psi). Most of the rest: a nearly stretched arm on a limit, where the exact optimum
  // lies within 3e-4 rad of it, inside this selector's limit margin (3 binary angles; with 1,
  // 237 of them, but the kernel's own G0s from a stretched start took 700 cycles more).
  EXPECT_LT(rescued, 330);
}
