// FK, joint points, types, limits and angle wrapping against cases worked by hand.
#include <gtest/gtest.h>

#include "kin_test_util.h"
#include "kinematics/arm_defaults.h"

using namespace kintest;

TEST(ArmModel, DefaultIsTheThesisArm) {
  const ArmModel& a = default_arm();
  EXPECT_FLOAT_EQ(a.link_mm[0], 150.0f);
  EXPECT_FLOAT_EQ(a.link_mm[1], 100.0f);
  EXPECT_FLOAT_EQ(a.link_mm[2], 100.0f);
  EXPECT_FLOAT_EQ(a.link_mm[3], 0.0f);
  EXPECT_FLOAT_EQ(a.base_height_mm, 150.0f);
  for (int i = 0; i < kJointCount; ++i) {
    EXPECT_NEAR(a.min_rad[i], -kPiF / 2, 1e-6);
    EXPECT_NEAR(a.max_rad[i], kPiF / 2, 1e-6);
  }
}

TEST(Forward, StretchedAlongX) {
  const Pose p = forward(default_arm(), Joints{{0, 0, 0, 0}});
  EXPECT_FLOAT_EQ(p.x_mm, 350.0f);
  EXPECT_NEAR(p.y_mm, 0.0f, 1e-5);
  EXPECT_FLOAT_EQ(p.z_mm, 150.0f);
  EXPECT_FLOAT_EQ(p.phi_rad, 0.0f);
}

TEST(Forward, RightAnglesByHand) {
  // theta = (90, -90, 90, 30) deg: link 1 up to (0, 150), link 2 right to (100, 150),
  // link 3 up to (100, 250); phi = 120 deg.
  const float h = kPiF / 2;
  const Joints q = {{h, -h, h, kPiF / 6}};
  const Pose p = forward(default_arm(), q);
  EXPECT_NEAR(p.x_mm, 100.0f, 1e-4);
  EXPECT_NEAR(p.y_mm, 250.0f, 1e-4);
  EXPECT_NEAR(p.phi_rad, 2 * kPiF / 3, 1e-6);
  float x[5], y[5];
  joint_points(default_arm(), q, x, y);
  const float ex[5] = {0, 0, 100, 100, 100}, ey[5] = {0, 150, 150, 250, 250};
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(x[i], ex[i], 1e-4) << i;
    EXPECT_NEAR(y[i], ey[i], 1e-4) << i;
  }
}

TEST(Forward, FourthLinkFollowsPhi) {
  ArmModel a = default_arm();
  a.link_mm[3] = 20.0f;
  const Pose p = forward(a, Joints{{0, 0, 0, kPiF / 2}});
  EXPECT_NEAR(p.x_mm, 350.0f, 1e-4);
  EXPECT_NEAR(p.y_mm, 20.0f, 1e-4);
}

TEST(Types, SignsWithZeroAsR) {
  EXPECT_EQ(classify(Joints{{0, 0.1f, 0.1f, 0}}), SolutionType::RR);
  EXPECT_EQ(classify(Joints{{0, 0.1f, -0.1f, 0}}), SolutionType::RL);
  EXPECT_EQ(classify(Joints{{0, -0.1f, 0.1f, 0}}), SolutionType::LR);
  EXPECT_EQ(classify(Joints{{0, -0.1f, -0.1f, 0}}), SolutionType::LL);
  EXPECT_EQ(classify(Joints{{0, 0.0f, 0.0f, 0}}), SolutionType::RR);
  EXPECT_EQ(classify(Joints{{0, -0.0f, -0.0f, 0}}), SolutionType::RR);
  EXPECT_EQ(classify(Joints{{0, -1e-30f, 0.0f, 0}}), SolutionType::LR);
}

TEST(Types, NamesRoundTrip) {
  const char* names[4] = {"RR", "RL", "LR", "LL"};
  for (int t = 0; t < 4; ++t) {
    EXPECT_STREQ(type_name((SolutionType)t), names[t]);
    SolutionType out;
    ASSERT_TRUE(parse_type(names[t], &out));
    EXPECT_EQ((int)out, t);
  }
  SolutionType out;
  EXPECT_TRUE(parse_type("lr", &out));
  EXPECT_EQ(out, SolutionType::LR);
  EXPECT_FALSE(parse_type("", &out));
  EXPECT_FALSE(parse_type("R", &out));
  EXPECT_FALSE(parse_type("RRR", &out));
  EXPECT_FALSE(parse_type("RX", &out));
  EXPECT_FALSE(parse_type(nullptr, &out));
  EXPECT_EQ(type_bit(SolutionType::LL), 8);
}

TEST(Limits, InsideEdgeOutsideNaN) {
  const ArmModel& a = default_arm();
  EXPECT_TRUE(within_limits(a, Joints{{0, 0, 0, 0}}));
  EXPECT_TRUE(within_limits(a, Joints{{a.max_rad[0], a.min_rad[1], 0, 0}}));
  EXPECT_FALSE(within_limits(a, Joints{{0, 0, 1.6f, 0}}));
  EXPECT_FALSE(within_limits(a, Joints{{0, 0, 0, -1.6f}}));
  EXPECT_FALSE(within_limits(a, Joints{{NAN, 0, 0, 0}}));
  EXPECT_FALSE(within_limits(a, Joints{{0, INFINITY, 0, 0}}));
}

TEST(Wrap, IntoHalfOpenCircle) {
  EXPECT_FLOAT_EQ(wrap_angle(0.5f), 0.5f);
  EXPECT_NEAR(wrap_angle(3 * kPiF / 2), -kPiF / 2, 1e-6);
  EXPECT_NEAR(wrap_angle(-3 * kPiF / 2), kPiF / 2, 1e-6);
  EXPECT_GT(wrap_angle(-kPiF), 0.0f);  // -pi maps to pi: (-pi, pi]
  EXPECT_NEAR(wrap_angle(101 * kPiF + 0.25f), -kPiF + 0.25f, 1e-3);
  for (float a = -50.0f; a < 50.0f; a += 0.37f) {
    const float w = wrap_angle(a);
    EXPECT_TRUE(w > -kPiF && w <= kPiF) << a;
    EXPECT_NEAR(cosf(w), cosf(a), 1e-4);
    EXPECT_NEAR(sinf(w), sinf(a), 1e-4);
  }
  EXPECT_STREQ(ik_status_text(IkStatus::Ok), "ok");
  EXPECT_STRNE(ik_status_text(IkStatus::Unreachable), ik_status_text(IkStatus::OutOfLimits));
}
