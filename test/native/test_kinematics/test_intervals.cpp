// Closed-form feasible psi intervals against dense sampling (K = 3600), and their edge cases.
#include <gtest/gtest.h>

#include "kin_test_util.h"

using namespace kintest;

namespace {

bool inside(const PsiIntervals& iv, int t, float psi, float pad) {
  for (int i = 0; i < iv.count[t]; ++i) {
    if (psi >= iv.items[t][i].from_rad - pad && psi <= iv.items[t][i].to_rad + pad) return true;
  }
  return false;
}

// Every sample feasible of type t lies in an interval of t, and every sample further than one
// step inside an interval of t is feasible of type t. Returns the number of mismatches.
int compare_with_sampling(const ArmModel& arm, float x, float y, int* feasible_samples) {
  const int k = 3600;
  const float step = 2 * kPiF / (k - 1);
  static Solution sols[2 * 3600];
  const int n = solve_sampled(arm, x, y, k, sols, 2 * k);
  PsiIntervals iv;
  const IkStatus s = feasible_psi(arm, x, y, &iv);
  *feasible_samples = n;
  int bad = 0;
  for (int i = 0; i < n; ++i) {
    if (!inside(iv, (int)sols[i].type, sols[i].psi_rad, step)) ++bad;
  }
  // Samples per (psi index, type) from the sampled set, then the converse direction.
  static bool hit[3600][4];
  for (int i = 0; i < k; ++i)
    for (int t = 0; t < 4; ++t) hit[i][t] = false;
  for (int i = 0; i < n; ++i) {
    const int idx = (int)lroundf((sols[i].psi_rad + kPiF) / step);
    hit[idx < 0 ? 0 : idx >= k ? k - 1 : idx][(int)sols[i].type] = true;
  }
  for (int t = 0; t < 4; ++t) {
    for (int j = 0; j < iv.count[t]; ++j) {
      const Interval& it = iv.items[t][j];
      EXPECT_LT(it.from_rad, it.to_rad);
      EXPECT_GE(it.from_rad, -kPiF - 1e-6f);
      EXPECT_LE(it.to_rad, kPiF + 1e-6f);
      for (int i = 0; i < k; ++i) {
        const float psi = -kPiF + step * i;
        if (psi > it.from_rad + step && psi < it.to_rad - step && !hit[i][t]) ++bad;
      }
    }
  }
  EXPECT_EQ(s == IkStatus::Ok, n > 0) << x << "," << y;
  return bad;
}

}  // namespace

TEST(Intervals, AgreeWithDenseSamplingOnAGrid) {
  const ArmModel& arm = default_arm();
  int points = 0, mismatched = 0;
  for (float x = -340; x <= 340; x += 20) {
    for (float y = -340; y <= 340; y += 20) {
      int feasible = 0;
      const int bad = compare_with_sampling(arm, x, y, &feasible);
      EXPECT_EQ(bad, 0) << "at " << x << "," << y;
      points += feasible > 0;
      mismatched += bad;
    }
  }
  EXPECT_GT(points, 300);
  EXPECT_EQ(mismatched, 0);
}

TEST(Intervals, AgreeWithDenseSamplingAtRandomPoints) {
  const ArmModel& arm = default_arm();
  Rng rng(7);
  for (int i = 0; i < 300; ++i) {
    const Pose p = forward(arm, random_joints(arm, &rng));
    int feasible = 0;
    EXPECT_EQ(compare_with_sampling(arm, p.x_mm, p.y_mm, &feasible), 0) << p.x_mm << "," << p.y_mm;
  }
}

TEST(Intervals, OtherLimitsAndLinks) {
  // An asymmetric arm with narrower, uneven limits exercises every kind of boundary.
  ArmModel arm = default_arm();
  arm.link_mm[0] = 120, arm.link_mm[1] = 90, arm.link_mm[2] = 60;
  const float mn[4] = {-2.0f, -0.5f, -2.5f, -1}, mx[4] = {1.0f, 2.6f, 0.7f, 1};
  for (int i = 0; i < 4; ++i) arm.min_rad[i] = mn[i], arm.max_rad[i] = mx[i];
  Rng rng(11);
  for (int i = 0; i < 150; ++i) {
    const float x = rng.range(-270, 270), y = rng.range(-270, 270);
    int feasible = 0;
    EXPECT_EQ(compare_with_sampling(arm, x, y, &feasible), 0) << x << "," << y;
  }
}

TEST(Intervals, NearFullReachByHand) {
  // At (345, 0) |P2| <= l1 + l2 = 250 holds for cos psi >= (345^2 + 100^2 - 250^2) / 69000:
  // each elbow covers |psi| <= acos(0.96413), split by theta3 = 0 into two types.
  PsiIntervals iv;
  ASSERT_EQ(feasible_psi(default_arm(), 345, 0, &iv), IkStatus::Ok);
  const float edge = acosf((345.0f * 345 + 100 * 100 - 250 * 250) / 69000.0f);
  for (int elbow = 0; elbow < 2; ++elbow) {
    const int ta = elbow * 2, tb = elbow * 2 + 1;  // RR/RL or LR/LL
    ASSERT_EQ(iv.count[ta], 1);
    ASSERT_EQ(iv.count[tb], 1);
    const float lo = fminf(iv.items[ta][0].from_rad, iv.items[tb][0].from_rad);
    const float hi = fmaxf(iv.items[ta][0].to_rad, iv.items[tb][0].to_rad);
    EXPECT_NEAR(lo, -edge, 1e-4);
    EXPECT_NEAR(hi, edge, 1e-4);
  }
  // The two types of an elbow meet where theta3 = 0: at a common boundary.
  EXPECT_FLOAT_EQ(iv.items[0][0].from_rad, iv.items[1][0].to_rad);
}

TEST(Intervals, BadInputUnreachableOutOfLimits) {
  PsiIntervals iv;
  const ArmModel& a = default_arm();
  EXPECT_EQ(feasible_psi(a, NAN, 0, &iv), IkStatus::InvalidInput);
  EXPECT_EQ(feasible_psi(a, 0, -INFINITY, &iv), IkStatus::InvalidInput);
  EXPECT_EQ(feasible_psi(a, 0, 0, nullptr), IkStatus::InvalidInput);
  EXPECT_EQ(feasible_psi(a, 351, 0, &iv), IkStatus::Unreachable);
  for (int t = 0; t < 4; ++t) EXPECT_EQ(iv.count[t], 0);
  EXPECT_EQ(feasible_psi(a, -300, 0, &iv), IkStatus::OutOfLimits);
  for (int t = 0; t < 4; ++t) EXPECT_EQ(iv.count[t], 0);
  ArmModel no_t4 = a;
  no_t4.min_rad[3] = 0.1f;  // theta4 = 0 excluded: nothing is feasible, as when sampled
  EXPECT_EQ(feasible_psi(no_t4, 250, 100, &iv), IkStatus::OutOfLimits);
}
