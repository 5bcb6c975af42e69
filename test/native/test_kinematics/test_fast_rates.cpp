// The polish's joint rates along the self-motion (fast::rates_at) against the exact ones.
#include <gtest/gtest.h>
#include <math.h>
#include <stdio.h>

#include <algorithm>

#include "kin_test_util.h"
#include "kinematics/fx_math.h"
#include "kinematics/ik_fast.h"

using namespace kintest;
namespace fx = redarm::kin::fx;
namespace fast = redarm::kin::fast;

namespace {

// d theta_i / d psi * 128 with the wrist held, from the angles: theta1' = l3 sin t3 /
// (l1 sin t2), theta2' = -l3 (l1 sin(t2 + t3) + l2 sin t3) / (l1 l2 sin t2).
void exact_rates(const ArmModel& arm, double t2, double t3, double out[3]) {
  const double l1 = arm.link_mm[0], l2 = arm.link_mm[1], l3 = arm.link_mm[2];
  out[0] = 128.0 * l3 * sin(t3) / (l1 * sin(t2));
  out[1] = -128.0 * l3 * (l1 * sin(t2 + t3) + l2 * sin(t3)) / (l1 * l2 * sin(t2));
  out[2] = 128.0 - out[0] - out[1];
}

}  // namespace

// Within 1 % and 1.5 units (of 128 per unit of psi) away from full stretch, the sign right
// and saturated, never wrapped, near it: the model's walk needs no more.
TEST(FastRates, MatchTheJacobianAndSaturateNearStretch) {
  const ArmModel& arm = default_arm();
  const fast::FxArm& fa = fast::prepared_arm(arm);
  Rng rng(47);
  int compared = 0, near_stretch = 0;
  double worst = 0;
  for (int i = 0; i < 20000; ++i) {
    const Joints q = random_joints(arm, &rng);
    const Pose p = forward(arm, q);
    fast::Target t = {};
    t.wx = (int16_t)lrintf(p.x_mm * 64.0f);
    t.wy = (int16_t)lrintf(p.y_mm * 64.0f);
    t.allowed = kAllTypes;
    const fx::Bam psi = fx::bam_of_rad(q.rad[0] + q.rad[1] + q.rad[2]);
    fast::Cand c[2];
    fast::evaluate(fa, t, psi, 3, c);
    const int e = q.rad[1] < 0 ? 1 : 0;
    if (c[e].cost == fast::kNoCost) continue;  // rounded out of its limits at an edge
    int16_t rate[4];
    fast::rates_at(fa, t, c[e], rate);
    const double t2 = fx::rad_of_bam(c[e].q[1]), t3 = fx::rad_of_bam(c[e].q[2]);
    double want[3];
    exact_rates(arm, t2, t3, want);
    for (int j = 0; j < 3; ++j) {
      if (fabs(sin(t2)) >= 0.1) {
        const double err = fabs(rate[j] - want[j]) - 0.01 * fabs(want[j]);
        worst = std::max(worst, err);
        EXPECT_LE(err, 1.5) << "joint " << j << " t2 " << t2 << " t3 " << t3 << ": " << rate[j]
                            << " for " << want[j];
      } else if (fabs(want[j]) > 4096.0) {
        EXPECT_EQ(rate[j] > 0, want[j] > 0) << "joint " << j << " t2 " << t2 << ": " << rate[j];
        EXPECT_GT(abs(rate[j]), 2048) << "joint " << j << " t2 " << t2 << ": " << rate[j];
      }
    }
    (fabs(sin(t2)) >= 0.1 ? compared : near_stretch)++;
  }
  printf("%d poses compared, worst excess over 1 %%: %.2f units; %d near full stretch\n", compared,
         worst, near_stretch);
  EXPECT_GT(compared, 15000);
}
