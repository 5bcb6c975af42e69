// The fixed-point boundaries of psi and the types they give, against the float intervals.
#include <gtest/gtest.h>
#include <stdio.h>

#include <algorithm>

#include "kin_test_util.h"
#include "kinematics/fx_math.h"
#include "kinematics/ik_fast.h"

using namespace kintest;
namespace fx = redarm::kin::fx;
namespace fast = redarm::kin::fast;

// Every psi where a precise solve's feasibility or type changes (either elbow, any type) lies
// within a few binary angles of one of the fixed-point boundaries: the type check's pieces
// are each of one kind, so solving a piece's middle speaks for all of it.
TEST(FastBounds, EveryChangeOfFeasibilityOrTypeIsAtABoundary) {
  const ArmModel& arm = default_arm();
  const fast::FxArm& fa = fast::prepared_arm(arm);
  Rng rng(31);
  int changes = 0, targets = 0, worst = 0;
  for (int i = 0; i < 60; ++i) {
    const Pose p = forward(arm, random_joints(arm, &rng));
    fast::Target t = {};
    t.wx = (int16_t)(p.x_mm * 64.0f);
    t.wy = (int16_t)(p.y_mm * 64.0f);
    t.w2_q12 = (int32_t)t.wx * t.wx + (int32_t)t.wy * t.wy;
    t.w_q6 = (int32_t)fx::sqrt_u32((uint32_t)t.w2_q12);
    t.allowed = kAllTypes;
    fx::Bam b[40];
    const uint8_t n = fast::psi_boundaries_fx(fa, t, b, 40);
    ASSERT_GT(n, 0);
    ++targets;
    auto state = [&](fx::Bam psi) {
      fast::Cand r[2];
      fast::evaluate(fa, t, psi, 3, r);
      return (r[0].cost != fast::kNoCost ? 1 + r[0].type : 0) * 8 + (r[1].cost != fast::kNoCost ? 1 + r[1].type : 0);
    };
    int prev = state(0);
    for (uint32_t psi = 1; psi <= 65536; ++psi) {
      const int now = state((fx::Bam)psi);
      if (now == prev) continue;
      prev = now;
      ++changes;
      uint16_t nearest = 0xFFFF;
      for (uint8_t k = 0; k < n; ++k) nearest = std::min<uint16_t>(nearest, fast::bam_distance(b[k], (fx::Bam)psi));
      // Near the reach's edge a boundary is ill-conditioned (|P2| changes slowly with psi)
      // and rounding flickers a solve's feasibility a few dozen binary angles about it.
      EXPECT_LE(nearest, 32) << "target " << p.x_mm << "," << p.y_mm << " psi " << (int16_t)psi;
      worst = std::max<int>(worst, nearest);
    }
  }
  printf("%d targets, %d changes of feasibility or type, the farthest %d binary angles from a "
         "boundary\n", targets, changes, worst);
  EXPECT_GT(changes, 4 * targets);
}

// feasible_types_fast gives feasible_psi's types and status: random targets, the edge of
// reach, the base, bad input.
TEST(FastBounds, FeasibleTypesAsFeasiblePsi) {
  const ArmModel& arm = default_arm();
  Rng rng(41);
  int isolated = 0, n = 0;
  auto check = [&](float x, float y) {
    PsiIntervals iv;
    const IkStatus want = feasible_psi(arm, x, y, &iv);
    TypeMask want_types = 0;
    for (int ty = 0; ty < 4 && want == IkStatus::Ok; ++ty)
      if (iv.count[ty]) want_types |= type_bit((SolutionType)ty);
    TypeMask got = 0xFF;
    const IkStatus st = feasible_types_fast(arm, x, y, &got);
    EXPECT_EQ(st, want) << x << "," << y;
    EXPECT_EQ(got & ~want_types, 0) << x << "," << y;  // never a type feasible_psi lacks
    for (int ty = 0; ty < 4; ++ty) {
      if (!((want_types & ~got) >> ty & 1)) continue;
      // A type it leaves out has only points: intervals under 1e-3 rad (the stretched arm).
      ++isolated;
      for (int k = 0; k < iv.count[ty]; ++k)
        EXPECT_LT(iv.items[ty][k].to_rad - iv.items[ty][k].from_rad, 1e-3f) << x << "," << y;
    }
    ++n;
  };
  for (int i = 0; i < 3000; ++i) {
    const Pose p = forward(arm, random_joints(arm, &rng));
    check(p.x_mm, p.y_mm);
  }
  for (int i = 0; i < 400; ++i) {  // all round the workspace, out of it too
    const float r = rng.range(0.0f, 360.0f), a = rng.range(-kPiF, kPiF);
    check(r * cosf(a), r * sinf(a));
  }
  check(349.99f, 0.0f);
  check(0.0f, 0.0f);
  check(NAN, 1.0f);
  printf("%d targets: the same status as feasible_psi; %d types of isolated points left out\n", n,
         isolated);
  EXPECT_LT(isolated, n / 200);
}
