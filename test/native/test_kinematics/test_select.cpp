// Selection: least sum |dtheta| against brute force, types, phi, the fast path, bad input.
#include <gtest/gtest.h>

#include "kin_test_util.h"

using namespace kintest;

namespace {

IkRequest request(float x, float y, TypeMask allowed = kAllTypes) {
  IkRequest r;
  r.x_mm = x;
  r.y_mm = y;
  r.has_phi = false;
  r.phi_rad = 0;
  r.allowed = allowed;
  return r;
}

void expect_valid(const ArmModel& arm, const IkRequest& req, const IkResult& r) {
  ASSERT_EQ(r.status, IkStatus::Ok);
  EXPECT_TRUE(within_limits(arm, r.q));
  EXPECT_EQ(r.type, classify(r.q));
  EXPECT_TRUE(req.allowed & type_bit(r.type));
  EXPECT_LT(xy_error_mm(arm, r.q, req.x_mm, req.y_mm), 0.05f);
  if (req.has_phi) {
    EXPECT_NEAR(wrap_angle(forward(arm, r.q).phi_rad - req.phi_rad), 0, 1e-4);
  }
}

}  // namespace

TEST(Select, AtTheCurrentPoseNothingMoves) {
  const ArmModel& arm = default_arm();
  const Joints cur = {{0.3f, 0.5f, -0.4f, 0.2f}};
  const Pose p = forward(arm, cur);
  const IkResult r = solve_nearest(arm, request(p.x_mm, p.y_mm), cur);
  expect_valid(arm, request(p.x_mm, p.y_mm), r);
  EXPECT_LT(joint_distance(r.q, cur), 1e-3f);
  EXPECT_EQ(r.q.rad[3], 0.2f);  // theta4 kept without phi
}

TEST(Select, SmallMovesTakeTheFastPathAndMatchTheGlobalOptimum) {
  const ArmModel& arm = default_arm();
  Rng rng(3);
  int compared = 0;
  float worst_excess = 0;
  for (int i = 0; i < 3000; ++i) {
    Joints cur = random_joints(arm, &rng);
    const Pose p = forward(arm, cur);
    const float x = p.x_mm + rng.range(-3, 3), y = p.y_mm + rng.range(-3, 3);
    const IkRequest req = request(x, y);
    const IkResult fast = solve_nearest(arm, req, cur);
    const IkResult slow = solve_nearest_global(arm, req, cur);
    if (slow.status != IkStatus::Ok) {
      EXPECT_EQ(fast.status, slow.status);
      continue;
    }
    expect_valid(arm, req, fast);
    // The fast paths are local, first-order methods: they land within their model tolerance
    // (3 x 3e-4 rad) or a few percent of the least cost (see ik_select_track, ik_select_local).
    const float cf = joint_distance(fast.q, cur), cs = joint_distance(slow.q, cur);
    EXPECT_LE(cf, cs * 1.03f + 1e-3f) << i;
    if (cf - cs > worst_excess) worst_excess = cf - cs;
    ++compared;
  }
  EXPECT_GT(compared, 2500);
  printf("fast path vs global: worst excess %.2e rad over %d moves\n", worst_excess, compared);
}

TEST(Select, GlobalIsNoWorseThanDenseSampling) {
  const ArmModel& arm = default_arm();
  Rng rng(5);
  for (int i = 0; i < 300; ++i) {
    const Joints cur = random_joints(arm, &rng);
    const Pose target = forward(arm, random_joints(arm, &rng));
    const TypeMask allowed = (TypeMask)(1 + (int)(rng.uniform() * 15));  // 1..15
    const IkRequest req = request(target.x_mm, target.y_mm, allowed);
    const IkResult r = solve_nearest(arm, req, cur);
    const float brute = brute_nearest_cost(arm, req, cur, 3600);
    if (brute >= 1e30f) {
      EXPECT_NE(r.status, IkStatus::Ok) << i;
      continue;
    }
    expect_valid(arm, req, r);
    EXPECT_LE(joint_distance(r.q, cur), brute + 1e-3f) << i;
  }
}

TEST(Select, RequiredOrientation) {
  const ArmModel& arm = default_arm();
  Rng rng(9);
  for (int i = 0; i < 300; ++i) {
    const Joints goal = random_joints(arm, &rng, true);
    const Pose p = forward(arm, goal);
    IkRequest req = request(p.x_mm, p.y_mm);
    req.has_phi = true;
    req.phi_rad = wrap_angle(p.phi_rad);
    const Joints cur = random_joints(arm, &rng, true);
    const IkResult r = solve_nearest(arm, req, cur);
    expect_valid(arm, req, r);  // goal itself is a solution, so one must be found
    EXPECT_LE(joint_distance(r.q, cur), brute_nearest_cost(arm, req, cur, 3600) + 1e-3f);
  }
}

TEST(Select, RequiredOrientationWithAFourthLink) {
  ArmModel arm = default_arm();
  arm.link_mm[3] = 30.0f;
  const Joints goal = {{0.2f, 0.6f, -0.3f, 0.4f}};
  const Pose p = forward(arm, goal);
  IkRequest req = request(p.x_mm, p.y_mm);
  req.has_phi = true;
  req.phi_rad = p.phi_rad;
  const IkResult r = solve_nearest(arm, req, Joints{{0, 0.1f, 0, 0}});
  expect_valid(arm, req, r);
}

TEST(Select, TypesAndStatuses) {
  const ArmModel& arm = default_arm();
  const Joints home = {{0, 0.5f, 0.5f, 0}};
  for (int t = 0; t < 4; ++t) {  // zone 6: every type on its own
    const IkRequest req = request(250, 100, type_bit((SolutionType)t));
    const IkResult r = solve_nearest(arm, req, home);
    expect_valid(arm, req, r);
    EXPECT_EQ((int)r.type, t);
  }
  // Near full reach on the x axis: every type exists; far out, none; behind, none in limits.
  EXPECT_EQ(solve_nearest(arm, request(400, 0), home).status, IkStatus::Unreachable);
  EXPECT_EQ(solve_nearest(arm, request(-300, 0), home).status, IkStatus::OutOfLimits);
  // (-120, 280) has only RL and RR solutions.
  EXPECT_EQ(solve_nearest(arm, request(-120, 280, type_bit(SolutionType::LL)), home).status,
            IkStatus::NoSolutionOfType);
  IkRequest req = request(345, 0);
  req.has_phi = true;
  req.phi_rad = 3.0f;  // |psi| <= 0.27 there, so theta4 = 3 - psi is beyond 90 deg
  EXPECT_EQ(solve_nearest(arm, req, home).status, IkStatus::OrientationOutOfLimits);
}

TEST(Select, BadInputChangesNothing) {
  const ArmModel& arm = default_arm();
  const Joints cur = {{0.1f, 0.2f, 0.3f, 0.4f}};
  IkRequest bad[6] = {request(NAN, 0), request(0, INFINITY), request(200, 0, 0),
                      request(200, 0, 0x10), request(200, 0), request(200, 0)};
  bad[4].has_phi = true;
  bad[4].phi_rad = NAN;
  for (int i = 0; i < 5; ++i) {
    const IkResult r = solve_nearest(arm, bad[i], cur);
    EXPECT_EQ(r.status, IkStatus::InvalidInput) << i;
    EXPECT_EQ(joint_distance(r.q, cur), 0.0f);
  }
  const Joints nan_cur = {{NAN, 0, 0, 0}};
  EXPECT_EQ(solve_nearest(arm, bad[5], nan_cur).status, IkStatus::InvalidInput);
  const IkResult u = solve_nearest(arm, request(500, 0), cur);
  EXPECT_EQ(u.status, IkStatus::Unreachable);
  EXPECT_EQ(joint_distance(u.q, cur), 0.0f);
}

TEST(Select, RoundTripOver20kTargets) {
  const ArmModel& arm = default_arm();
  Rng rng(13);
  float worst = 0;
  for (int i = 0; i < 20000; ++i) {
    const Pose p = forward(arm, random_joints(arm, &rng));
    const Joints cur = random_joints(arm, &rng, true);
    const IkResult r = solve_nearest(arm, request(p.x_mm, p.y_mm), cur);
    ASSERT_EQ(r.status, IkStatus::Ok) << p.x_mm << "," << p.y_mm;
    ASSERT_TRUE(within_limits(arm, r.q));
    const float e = xy_error_mm(arm, r.q, p.x_mm, p.y_mm);
    ASSERT_LT(e, 0.05f);
    worst = e > worst ? e : worst;
  }
  printf("solve_nearest round trip: worst %.2e mm\n", worst);
}
