// solve_track: psi (the tool's orientation) held along interpolated lines, exact, continuous.
#include <gtest/gtest.h>

#include "kin_test_util.h"

using namespace kintest;

namespace {

IkRequest at(float x, float y) {
  IkRequest r = {x, y, false, 0.0f, kAllTypes};
  return r;
}

}  // namespace

TEST(Track, LinesOfSmallStepsHoldPsiExactly) {
  const ArmModel& arm = default_arm();
  Rng rng(29);
  int steps = 0, held = 0, keepable = 0;
  for (int line = 0; line < 300; ++line) {
    Joints cur = random_joints(arm, &rng, true);
    const Pose start = forward(arm, cur);
    const float dir = rng.range(-kPiF, kPiF);
    for (int k = 1; k <= 60; ++k) {
      const float x = start.x_mm + k * cosf(dir), y = start.y_mm + k * sinf(dir);
      const IkResult r = solve_track(arm, at(x, y), cur);
      if (r.status != IkStatus::Ok) break;  // left the workspace
      ++steps;
      ASSERT_TRUE(within_limits(arm, r.q));
      ASSERT_EQ(r.type, classify(r.q));
      ASSERT_LT(xy_error_mm(arm, r.q, x, y), 0.05f);
      const float psi_prev = cur.rad[0] + cur.rad[1] + cur.rad[2];
      const float psi = r.q.rad[0] + r.q.rad[1] + r.q.rad[2];
      // Whenever holding psi is possible, that is the answer: the exact keep-psi solve.
      Joints ref;
      const bool keep = solve_at_psi(arm, x, y, psi_prev, cur.rad[1] < 0 ? Elbow::L : Elbow::R, &ref);
      ref.rad[3] = cur.rad[3];
      if (keep && within_limits(arm, ref)) {
        ++keepable;
        bool same = fabsf(wrap_angle(psi - psi_prev)) < 1e-5f && r.q.rad[3] == cur.rad[3];
        for (int i = 0; i < 3; ++i) same = same && fabsf(r.q.rad[i] - ref.rad[i]) < 2e-4f;
        held += same;
      }
      cur = r.q;
    }
  }
  EXPECT_GT(steps, 5000);
  // A few keepable steps may take the exact paths instead (a link turning fast near the
  // reach edge); they are then the nearest solution, still continuous.
  EXPECT_GE(held, keepable * 99 / 100);
  printf("solve_track: %d steps, psi could be held in %d, held in %d\n", steps, keepable, held);
}

TEST(Track, OrientationFollowsPhi) {
  const ArmModel& arm = default_arm();
  Joints cur = {{0.2f, 0.9f, -0.5f, 0.1f}};
  const Pose p = forward(arm, cur);
  IkRequest req = at(p.x_mm + 1.0f, p.y_mm);
  req.has_phi = true;
  req.phi_rad = p.phi_rad;  // hold phi: with psi held, theta4 stays too
  const IkResult r = solve_track(arm, req, cur);
  ASSERT_EQ(r.status, IkStatus::Ok);
  EXPECT_NEAR(r.q.rad[3], 0.1f, 1e-5);
  EXPECT_NEAR(forward(arm, r.q).phi_rad, p.phi_rad, 1e-5);
  EXPECT_LT(xy_error_mm(arm, r.q, req.x_mm, req.y_mm), 0.05f);
}

TEST(Track, BlockedByALimitSlidesAlongIt) {
  const ArmModel& arm = default_arm();
  // theta1 at its limit: of 16 directions of a 2 mm step, those where holding psi would need
  // theta1 < -90 deg must stop theta1 just inside the limit and turn psi instead.
  const Joints cur = {{arm.min_rad[0], 0.8f, 0.3f, 0}};
  const Pose p = forward(arm, cur);
  int blocked = 0;
  for (int k = 0; k < 16; ++k) {
    const IkRequest req = at(p.x_mm + 2.0f * cosf(k * kPiF / 8), p.y_mm + 2.0f * sinf(k * kPiF / 8));
    Joints keep;
    ASSERT_TRUE(solve_at_psi(arm, req.x_mm, req.y_mm, p.phi_rad, Elbow::R, &keep));
    const IkResult r = solve_track(arm, req, cur);
    ASSERT_EQ(r.status, IkStatus::Ok);
    EXPECT_TRUE(within_limits(arm, r.q));
    EXPECT_LT(xy_error_mm(arm, r.q, req.x_mm, req.y_mm), 0.05f);
    if (within_limits(arm, keep)) continue;
    ++blocked;
    EXPECT_NEAR(r.q.rad[0], arm.min_rad[0], 1e-3f) << k;
    const IkResult n = solve_nearest(arm, req, cur);  // sliding is about as short
    EXPECT_LE(joint_distance(r.q, cur), joint_distance(n.q, cur) * 1.2f + 1e-3f) << k;
  }
  EXPECT_GE(blocked, 4);
}

TEST(Track, OutwardToTheEdgeOfReach) {
  // Straight out along +x to 349.9 mm: holding psi runs out of reach long before; psi must
  // turn towards the edge (every step stays solvable: the stretched arm is within limits).
  const ArmModel& arm = default_arm();
  for (float y0 : {0.0f, 40.0f, -80.0f}) {
    Joints cur = {{0.2f, 0.6f, -0.9f, 0.0f}};
    const Pose p = forward(arm, cur);
    const float x_end = sqrtf(349.9f * 349.9f - y0 * y0);
    const int n = 200;
    for (int k = 1; k <= n; ++k) {
      const float s = (float)k / n;
      const float x = p.x_mm + (x_end - p.x_mm) * s, y = p.y_mm + (y0 - p.y_mm) * s;
      const IkResult r = solve_track(arm, at(x, y), cur);
      ASSERT_EQ(r.status, IkStatus::Ok) << y0 << " step " << k;
      ASSERT_TRUE(within_limits(arm, r.q));
      ASSERT_LT(xy_error_mm(arm, r.q, x, y), 0.05f);
      ASSERT_LT(joint_distance(r.q, cur), 0.5f) << k;  // continuous: no jump to another branch
      cur = r.q;
    }
  }
}

TEST(Track, TheCacheOnlySpeedsUp) {
  // The same step from the same configuration, once with the cache holding it (the previous
  // result) and once after the cache was taken by another configuration: the same answer.
  const ArmModel& arm = default_arm();
  Rng rng(31);
  for (int i = 0; i < 500; ++i) {
    const Joints start = random_joints(arm, &rng);
    const Pose p = forward(arm, start);
    const IkResult first = solve_track(arm, at(p.x_mm + 0.5f, p.y_mm), start);
    if (first.status != IkStatus::Ok) continue;
    const IkRequest next = at(p.x_mm + 1.0f, p.y_mm + 0.3f);
    const IkResult warm = solve_track(arm, next, first.q);
    (void)solve_track(arm, at(150, 150), random_joints(arm, &rng));  // the cache moves on
    const IkResult cold = solve_track(arm, next, first.q);
    // Equal up to float rounding, which near the stretched arm (theta2 -> 0) is amplified in
    // the angles (by 1 / sin theta2), not in the position.
    ASSERT_EQ(warm.status, cold.status);
    for (int k = 0; k < 4; ++k) ASSERT_NEAR(warm.q.rad[k], cold.q.rad[k], 2e-4f) << i;
    ASSERT_LT(xy_error_mm(arm, warm.q, forward(arm, cold.q).x_mm, forward(arm, cold.q).y_mm), 1e-3f);
    const IkResult n_warm = solve_nearest(arm, next, warm.q);
    (void)solve_nearest(arm, at(150, 150), random_joints(arm, &rng));
    const IkResult n_cold = solve_nearest(arm, next, warm.q);
    ASSERT_EQ(n_warm.status, n_cold.status);
    for (int k = 0; k < 4; ++k) ASSERT_NEAR(n_warm.q.rad[k], n_cold.q.rad[k], 2e-4f) << i;
  }
}

TEST(Track, BadInputAndUnreachable) {
  const ArmModel& arm = default_arm();
  const Joints cur = {{0.1f, 0.2f, 0.3f, 0.4f}};
  EXPECT_EQ(solve_track(arm, at(NAN, 0), cur).status, IkStatus::InvalidInput);
  const Joints bad = {{0.1f, INFINITY, 0.3f, 0.4f}};
  EXPECT_EQ(solve_track(arm, at(200, 0), bad).status, IkStatus::InvalidInput);
  const IkResult r = solve_track(arm, at(400, 0), cur);
  EXPECT_EQ(r.status, IkStatus::Unreachable);
  EXPECT_EQ(joint_distance(r.q, cur), 0.0f);
}
