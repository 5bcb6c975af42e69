// Sampled IK: a case by hand, the round trip over 10^5 targets, limits, types, bad input.
#include <gtest/gtest.h>

#include "kin_test_util.h"

using namespace kintest;

TEST(SolveAtPsi, RightAngledArmByHand) {
  // Wrist (100, 250) with link 3 pointing up (psi = 90 deg): P2 = (100, 150), |P2|^2 = 32500,
  // c2 = 0 so theta2 = +-90 deg. Elbow L: theta1 = 90, theta2 = -90, theta3 = 90.
  Joints q;
  ASSERT_TRUE(solve_at_psi(default_arm(), 100, 250, kPiF / 2, Elbow::L, &q));
  EXPECT_NEAR(q.rad[0], kPiF / 2, 1e-5);
  EXPECT_NEAR(q.rad[1], -kPiF / 2, 1e-5);
  EXPECT_NEAR(q.rad[2], kPiF / 2, 1e-5);
  EXPECT_EQ(q.rad[3], 0.0f);
  // Elbow R: theta1 = atan2(150, 100) - atan2(100, 150), theta2 = 90 deg.
  ASSERT_TRUE(solve_at_psi(default_arm(), 100, 250, kPiF / 2, Elbow::R, &q));
  EXPECT_NEAR(q.rad[0], atan2(150.0, 100.0) - atan2(100.0, 150.0), 1e-5);
  EXPECT_NEAR(q.rad[1], kPiF / 2, 1e-5);
  EXPECT_LT(xy_error_mm(default_arm(), q, 100, 250), 1e-3);
  EXPECT_FALSE(solve_at_psi(default_arm(), 400, 0, 0, Elbow::R, &q));  // |P2| = 300 > 250
  EXPECT_FALSE(solve_at_psi(default_arm(), NAN, 0, 0, Elbow::R, &q));
}

TEST(Sampled, StretchedTargetHasTheStraightArm) {
  Solution s[8];
  const int n = solve_sampled(default_arm(), 350, 0, 361, s, 8);
  ASSERT_GE(n, 1);  // psi = 0 is the sample 180; both elbows give theta = 0
  for (int i = 0; i < n && i < 8; ++i) {
    EXPECT_NEAR(s[i].psi_rad, 0.0f, 1e-6);
    EXPECT_NEAR(s[i].q.rad[1], 0.0f, 1e-3);
    EXPECT_EQ(s[i].type, classify(s[i].q));
  }
}

TEST(Sampled, RoundTripOver100kTargets) {
  const ArmModel& arm = default_arm();
  Rng rng(1);
  static Solution sols[2 * 72];
  double worst = 0, total = 0;
  long checked = 0;
  for (int i = 0; i < 100000; ++i) {
    const Joints q = random_joints(arm, &rng);
    const Pose p = forward(arm, q);
    const int n = solve_sampled(arm, p.x_mm, p.y_mm, 72, sols, 2 * 72);
    ASSERT_GE(n, 0);
    ASSERT_LE(n, 2 * 72);
    for (int k = 0; k < n; ++k) {
      const Solution& s = sols[k];
      ASSERT_TRUE(within_limits(arm, s.q)) << i;
      ASSERT_EQ(s.type, classify(s.q));
      ASSERT_NEAR(wrap_angle(s.q.rad[0] + s.q.rad[1] + s.q.rad[2] - s.psi_rad), 0.0f, 1e-5);
      const float e = xy_error_mm(arm, s.q, p.x_mm, p.y_mm);
      ASSERT_LT(e, 0.05f) << "target " << p.x_mm << "," << p.y_mm;
      worst = e > worst ? e : worst;
      total += e;
      ++checked;
    }
  }
  EXPECT_GT(checked, 1000000);
  RecordProperty("worst_mm", std::to_string(worst));
  printf("sampled round trip: %ld solutions, worst %.2e mm, mean %.2e mm\n", checked, worst,
         total / checked);
}

TEST(Sampled, EveryTypeSomewhereAndCountsAgreeWithTruncation) {
  Solution sols[720];
  const int n = solve_sampled(default_arm(), 250, 100, 360, sols, 720);
  ASSERT_GT(n, 0);
  int per_type[4] = {0, 0, 0, 0};
  for (int i = 0; i < n; ++i) per_type[(int)sols[i].type]++;
  for (int t = 0; t < 4; ++t) EXPECT_GT(per_type[t], 0) << type_name((SolutionType)t);
  Solution few[3];
  EXPECT_EQ(solve_sampled(default_arm(), 250, 100, 360, few, 3), n);  // truncated, count kept
  EXPECT_EQ(solve_sampled(default_arm(), 250, 100, 360, nullptr, 0), n);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(few[i].psi_rad, sols[i].psi_rad);
}

TEST(Sampled, BadInputAndUnreachable) {
  Solution s[4];
  const ArmModel& a = default_arm();
  EXPECT_EQ(solve_sampled(a, NAN, 0, 36, s, 4), -1);
  EXPECT_EQ(solve_sampled(a, 0, INFINITY, 36, s, 4), -1);
  EXPECT_EQ(solve_sampled(a, 100, 0, 1, s, 4), -1);
  EXPECT_EQ(solve_sampled(a, 100, 0, 36, s, -1), -1);
  EXPECT_EQ(solve_sampled(a, 100, 0, 36, nullptr, 4), -1);
  EXPECT_EQ(solve_sampled(a, 400, 0, 360, s, 4), 0);    // beyond l1 + l2 + l3
  EXPECT_EQ(solve_sampled(a, -300, 0, 360, s, 4), 0);   // reachable only outside the limits
  ArmModel bad = a;
  bad.link_mm[0] = NAN;
  EXPECT_EQ(solve_sampled(bad, 100, 0, 36, s, 4), -1);
}
