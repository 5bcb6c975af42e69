// Jacobian against central finite differences of FK; manipulability against its closed form.
#include <gtest/gtest.h>

#include "kin_test_util.h"

using namespace kintest;

namespace {

// FK in double precision for the reference differences (float steps would drown in rounding).
void fk_double(const ArmModel& arm, const double q[4], double out[3]) {
  double a = 0, x = 0, y = 0;
  for (int i = 0; i < 4; ++i) {
    a += q[i];
    x += arm.link_mm[i] * cos(a);
    y += arm.link_mm[i] * sin(a);
  }
  out[0] = x, out[1] = y, out[2] = a;
}

}  // namespace

TEST(Jacobian, MatchesFiniteDifferences) {
  ArmModel arm = default_arm();
  arm.link_mm[3] = 25.0f;  // theta4 then moves the tool too
  Rng rng(17);
  for (int n = 0; n < 2000; ++n) {
    const Joints q = random_joints(arm, &rng, true);
    float j[3][kJointCount];
    jacobian(arm, q, j);
    for (int c = 0; c < kJointCount; ++c) {
      double qp[4], qm[4], fp[3], fm[3];
      for (int i = 0; i < 4; ++i) qp[i] = qm[i] = q.rad[i];
      qp[c] += 1e-6;
      qm[c] -= 1e-6;
      fk_double(arm, qp, fp);
      fk_double(arm, qm, fm);
      for (int r = 0; r < 3; ++r) EXPECT_NEAR(j[r][c], (fp[r] - fm[r]) / 2e-6, 2e-3) << r << c;
    }
  }
}

TEST(Jacobian, ByHandAtTheStretchedArm) {
  float j[3][kJointCount];
  jacobian(default_arm(), Joints{{0, 0, 0, 0}}, j);
  const float ey[4] = {350, 200, 100, 0};
  for (int c = 0; c < 4; ++c) {
    EXPECT_NEAR(j[0][c], 0, 1e-4);
    EXPECT_NEAR(j[1][c], ey[c], 1e-4);
    EXPECT_EQ(j[2][c], 1.0f);
  }
  EXPECT_NEAR(manipulability(default_arm(), Joints{{0, 0, 0, 0}}), 0.0f, 1e-2);
}

TEST(Manipulability, ClosedFormL1L2SinTheta2) {
  const ArmModel& arm = default_arm();
  Rng rng(19);
  for (int n = 0; n < 10000; ++n) {
    const Joints q = random_joints(arm, &rng, true);
    const float expect = arm.link_mm[0] * arm.link_mm[1] * fabsf(sinf(q.rad[1]));
    EXPECT_NEAR(manipulability(arm, q), expect, 1e-3f * 15000.0f * 1e-3f + 2e-3f * expect);
  }
  // theta2 = 90 deg is the best posture of the positioning chain: w = l1 l2.
  EXPECT_NEAR(manipulability(arm, Joints{{0.3f, kPiF / 2, -0.7f, 0}}), 15000.0f, 0.1f);
}

TEST(Manipulability, FullJacobianIsAtLeastThePositioningBlock) {
  // By Cauchy-Binet det(J J^T) is the sum of the squared 3 x 3 minors, one of which is the
  // positioning block: the full measure never falls below it.
  const ArmModel& arm = default_arm();
  Rng rng(23);
  for (int n = 0; n < 2000; ++n) {
    const Joints q = random_joints(arm, &rng, true);
    EXPECT_GE(manipulability_full(arm, q) + 1e-2f, manipulability(arm, q));
  }
  // theta2 = 0: the positioning block is singular, the full one is not while theta3 bends
  // link 3 (joint 4 then supplies the lost direction); fully stretched, both are singular.
  EXPECT_NEAR(manipulability(arm, Joints{{0, 0, 0.5f, 0}}), 0.0f, 1e-2);
  EXPECT_GT(manipulability_full(arm, Joints{{0, 0, 0.5f, 0}}), 1.0f);
  EXPECT_NEAR(manipulability_full(arm, Joints{{0, 0, 0, 0}}), 0.0f, 1.0f);
}
