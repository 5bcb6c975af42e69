// The fixed-point selector: its functions against libm, and its choices against the exact one.
#include <gtest/gtest.h>
#include <stdio.h>
#include <string.h>

#include <algorithm>
#include <limits>
#include <vector>

#include "kin_test_util.h"
#include "kinematics/fx_math.h"

using namespace kintest;
namespace fx = redarm::kin::fx;

namespace {

double bam_error(fx::Bam a, double rad) {
  double d = fx::rad_of_bam(a) - rad;
  while (d > M_PI) d -= 2 * M_PI;
  while (d < -M_PI) d += 2 * M_PI;
  return fabs(d);
}

}  // namespace

TEST(FastMath, SinCosOverEveryBinaryAngle) {
  double worst = 0;
  for (uint32_t a = 0; a < 65536; ++a) {
    const fx::SinCos sc = fx::sincos_q15((fx::Bam)a);
    const double r = a * 2 * M_PI / 65536.0;
    worst = std::max(worst, fabs(sc.c / 32768.0 - cos(r)));
    worst = std::max(worst, fabs(sc.s / 32768.0 - sin(r)));
  }
  EXPECT_LT(worst, 5e-5);
}

// rad_of_bam builds its float from an integer product: the same bits as the float multiply.
TEST(FastMath, RadOfBamIsTheFloatProductForEveryBinaryAngle) {
  int differ = 0;
  for (uint32_t a = 0; a < 65536; ++a) {
    const float want = (float)(int16_t)a * fx::kRadPerBam, got = fx::rad_of_bam((fx::Bam)a);
    differ += memcmp(&want, &got, sizeof(got)) != 0;
  }
  EXPECT_EQ(differ, 0);
}

TEST(FastMath, Atan2AcrossOctantsAndMagnitudes) {
  Rng rng(11);
  double worst = 0;
  for (int i = 0; i < 200000; ++i) {
    const int bits = 1 + (int)(rng.uniform() * 30);
    const double scale = ldexp(1.0, bits);
    const int32_t x = (int32_t)((rng.uniform() * 2 - 1) * scale);
    const int32_t y = (int32_t)((rng.uniform() * 2 - 1) * scale);
    if (x == 0 && y == 0) continue;
    // Inputs of few bits are coarse directions: judge them against their own angle.
    worst = std::max(worst, bam_error(fx::atan2_bam(y, x), atan2((double)y, (double)x)));
  }
  EXPECT_LT(worst, 1e-4);
  EXPECT_EQ(fx::atan2_bam(0, 0), 0);
  EXPECT_EQ(fx::atan2_bam(0, 5), 0);
  EXPECT_EQ(fx::atan2_bam(5, 0), fx::kBamQuarter);
  EXPECT_EQ(fx::atan2_bam(0, -5), fx::kBamHalf);
  EXPECT_EQ(fx::atan2_bam(-5, 0), (fx::Bam)(0u - fx::kBamQuarter));
}

TEST(FastMath, QuotientWithinRelativeErrorAndSaturated) {
  uint64_t lcg = 3;
  auto next = [&lcg]() {
    lcg = lcg * 6364136223846793005ull + 1442695040888963407ull;
    return (int32_t)(lcg >> 32);
  };
  double worst = 0;
  for (int i = 0; i < 200000; ++i) {
    const int32_t num = next() >> (i % 31), den = next() >> ((i / 31) % 31);
    const uint8_t k = (uint8_t)(i % 12);
    const double want = ldexp((double)num, k) / (double)den;
    const int16_t got = fx::quotient_sat(num, fx::divisor_of(den), k);
    if (den == 0 || fabs(want) >= 32767.0) {
      EXPECT_EQ(got, num == 0 ? 0 : (want > 0 || (den == 0 && (num > 0) != (den < 0))) ? 32767 : -32767)
          << num << " " << den;
      continue;
    }
    // Rounded to an integer: half a unit, plus the reciprocal table's relative error.
    worst = std::max(worst, (fabs(got - want) - 0.5) / std::max(1.0, fabs(want)));
  }
  EXPECT_LT(worst, 1.5e-4);
}

TEST(FastMath, FixedOfFloatTruncatesLikeTheCast) {
  uint64_t lcg = 5;
  int tested = 0;
  for (int i = 0; i < 100000; ++i) {
    lcg = lcg * 6364136223846793005ull + 1442695040888963407ull;
    const float v = ldexpf((float)(int32_t)(lcg >> 32) / 2147483648.0f, (int)(i % 40) - 20);
    const uint8_t f = (uint8_t)(i % 10);
    const int32_t limit = 1 << (i % 28 + 1);
    int32_t got = 12345;
    const bool ok = fx::fixed_of_float(v, f, limit, &got);
    const double scaled = ldexp((double)v, f);
    EXPECT_EQ(ok, fabs(scaled) < limit) << v;
    if (ok) {
      EXPECT_EQ(got, (int32_t)scaled) << v;
      ++tested;
    }
  }
  EXPECT_GT(tested, 10000);
  int32_t out = 0;
  EXPECT_FALSE(fx::fixed_of_float(std::numeric_limits<float>::quiet_NaN(), 0, 1000, &out));
  EXPECT_FALSE(fx::fixed_of_float(std::numeric_limits<float>::infinity(), 0, 1000, &out));
  EXPECT_FALSE(fx::fixed_of_float(-std::numeric_limits<float>::infinity(), 0, 1000, &out));
  EXPECT_TRUE(fx::fixed_of_float(-0.0f, 6, 1000, &out));
  EXPECT_EQ(out, 0);
}

TEST(FastMath, BinaryAngleOfRadRoundsToNearest) {
  for (int i = -200000; i <= 200000; i += 7) {
    const float rad = (float)i * 1e-4f;
    const double exact = (double)rad * fx::kBamPerRad;
    const fx::Bam got = fx::bam_of_rad(rad);
    const int32_t want = (int32_t)lround(exact);
    // The float product rounds first: within one unit of the exact value, else equal.
    const int16_t diff = (int16_t)(fx::Bam)(got - (fx::Bam)want);
    EXPECT_LE(abs(diff), fabs(fabs(exact - trunc(exact)) - 0.5) < 1e-2 ? 1 : 0) << rad << " " << exact << " " << got << " " << want;
  }
}

TEST(FastMath, SquareRootRelativeError) {
  Rng rng(12);
  double worst = 0;
  for (int i = 0; i < 200000; ++i) {
    const uint32_t x = (uint32_t)(rng.uniform() * ldexp(1.0, 1 + (int)(rng.uniform() * 31)));
    const double want = sqrt((double)x);
    const double got = fx::sqrt_u32(x);
    // Rounded to an integer: within half a unit plus the table's relative error.
    worst = std::max(worst, (fabs(got - want) - 0.5) / want);
  }
  EXPECT_LT(worst, 4e-5);
  EXPECT_EQ(fx::sqrt_u32(0), 0u);
  EXPECT_NEAR((double)fx::sqrt_u32(0xFFFFFFFFu), 65536.0, 1.0);
}

namespace {

struct Quality {
  int cases = 0, fallbacks = 0, worse = 0, type_checks = 0, exact_checks = 0, hair_flips = 0;
  std::vector<float> excess;
  float worst_fk_mm = 0;
};

// Random moves from random configurations: the fast selector against the exact one, with
// the kernel's policy (the current type when it can, else any).
Quality compare(const ArmModel& arm, int n, bool with_phi, uint64_t seed) {
  Rng rng(seed);
  Quality qa;
  for (int i = 0; i < n; ++i) {
    const Joints cur = random_joints(arm, &rng, with_phi);
    const Joints goal = random_joints(arm, &rng, with_phi);
    const Pose p = forward(arm, goal);
    IkRequest req = {p.x_mm, p.y_mm, with_phi, p.phi_rad, type_bit(classify(cur))};
    IkResult want = solve_nearest_global(arm, req, cur);
    if (want.status != IkStatus::Ok) {
      req.allowed = kAllTypes;
      want = solve_nearest_global(arm, req, cur);
    }
    req.allowed = kAllTypes;
    const uint32_t fb = fast_ik_stats().fallbacks, tc = fast_ik_stats().type_checks,
                   xc = fast_ik_stats().exact_type_checks;
    const IkResult got = solve_nearest_fast(arm, req, cur, type_bit(classify(cur)));
    qa.fallbacks += fast_ik_stats().fallbacks != fb;
    qa.type_checks += fast_ik_stats().type_checks != tc;
    qa.exact_checks += fast_ik_stats().exact_type_checks != xc;
    EXPECT_EQ(got.status, want.status);
    if (want.status != IkStatus::Ok || got.status != IkStatus::Ok) continue;
    ++qa.cases;
    EXPECT_TRUE(within_limits(arm, got.q));
    EXPECT_EQ(got.type, classify(got.q));
    // The current type when the exact selector keeps it, too; except by a hair: where the
    // exact answer has theta2 or theta3 within 0.02 rad of 0 (mostly the stretched arm with
    // a joint on its limit, a sliver of psi under 1e-4 rad wide), which binary angles and
    // 1/64 mm cannot resolve. Those take the other type's least motion, and are counted.
    const bool kept = got.type == classify(cur), want_kept = want.type == classify(cur);
    if (kept != want_kept && (fabsf(want.q.rad[1]) < 0.02f || fabsf(want.q.rad[2]) < 0.02f)) {
      ++qa.hair_flips;
      continue;
    }
    EXPECT_EQ(kept, want_kept) << i;
    qa.worst_fk_mm = std::max(qa.worst_fk_mm, xy_error_mm(arm, got.q, p.x_mm, p.y_mm));
    if (with_phi) {
      EXPECT_NEAR(wrap_angle(forward(arm, got.q).phi_rad - p.phi_rad), 0, 3e-4);
    }
    const float ex = joint_distance(got.q, cur) - joint_distance(want.q, cur);
    qa.excess.push_back(ex);
    if (ex > 0.02f + 0.02f * joint_distance(want.q, cur)) ++qa.worse;
  }
  std::sort(qa.excess.begin(), qa.excess.end());
  return qa;
}

void report(const char* name, const Quality& q) {
  const size_t n = q.excess.size();
  printf("%s: %d type checks (%d asked solve_nearest), %d type decisions by a hair\n", name,
         q.type_checks, q.exact_checks, q.hair_flips);
  printf("%s: %d cases, %d fallbacks, excess median %.4f p90 %.4f p99 %.4f max %.4f rad, "
         "%d beyond 0.02 + 2 %%, worst FK %.4f mm\n",
         name, q.cases, q.fallbacks, q.excess[n / 2], q.excess[n * 9 / 10], q.excess[n * 99 / 100],
         q.excess[n - 1], q.worse, q.worst_fk_mm);
}

void expect_near_optimal(const Quality& q, int n) {
  const size_t m = q.excess.size();
  ASSERT_GT(m, (size_t)(n * 3 / 4));
  // Measured (seeded, so exact): median 0.003 / 0.0006, p90 0.016 / 0.018, p99 0.20 / 0.10 rad.
  EXPECT_LT(q.excess[m / 2], 0.01f);
  EXPECT_LT(q.excess[m * 9 / 10], 0.05f);
  EXPECT_LT(q.excess[m * 99 / 100], 0.4f);
  // The "exact" selector is a search too (within about 1e-3 rad, at worst a few hundredths,
  // of brute force): now and then this one does better.
  EXPECT_GT(q.excess[0], -0.05f);
  EXPECT_LT(q.worse, n / 20);
  EXPECT_LT(q.fallbacks, n / 100);
  EXPECT_LE(q.hair_flips, n / 400);
  EXPECT_LT(q.worst_fk_mm, 0.1f);
}

}  // namespace

TEST(FastSelect, RandomMovesAgainstTheExactSelector) {
  const Quality q = compare(default_arm(), 2000, false, 21);
  report("no phi", q);
  expect_near_optimal(q, 2000);
}

TEST(FastSelect, RandomMovesWithOrientation) {
  const Quality q = compare(default_arm(), 2000, true, 22);
  report("phi", q);
  expect_near_optimal(q, 2000);
}

TEST(FastSelect, AnArmWithoutItsTableUsesThePreciseSolve) {
  ArmModel arm = default_arm();
  arm.link_mm[0] = 130.0f;  // not the generated table's l1
  arm.link_mm[2] = 80.0f;
  const Quality q = compare(arm, 400, false, 23);
  report("uneven arm", q);
  expect_near_optimal(q, 400);
}

TEST(FastSelect, OneAllowedTypeAndItsAbsence) {
  const ArmModel& arm = default_arm();
  Rng rng(24);
  int ok = 0, none = 0;
  for (int i = 0; i < 400; ++i) {
    const Joints cur = random_joints(arm, &rng);
    const Pose p = forward(arm, random_joints(arm, &rng));
    const TypeMask only = type_bit((SolutionType)(i % 4));
    const IkRequest req = {p.x_mm, p.y_mm, false, 0.0f, only};
    const IkResult want = solve_nearest_global(arm, req, cur);
    const IkResult got = solve_nearest_fast(arm, req, cur);
    ASSERT_EQ(got.status, want.status) << i;
    if (got.status == IkStatus::Ok) {
      ++ok;
      EXPECT_EQ(type_bit(got.type), only);
      EXPECT_TRUE(within_limits(arm, got.q));
    } else {
      ++none;
      for (int j = 0; j < kJointCount; ++j) EXPECT_EQ(got.q.rad[j], cur.rad[j]);  // nothing moves
    }
  }
  EXPECT_GT(ok, 100);
  EXPECT_GT(none, 20);
}

TEST(FastSelect, BadInputAndUnreachableTargetsChangeNothing) {
  const ArmModel& arm = default_arm();
  const Joints cur = {{0.2f, 0.4f, -0.3f, 0.1f}};
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const IkRequest bad[] = {{nan, 10, false, 0, kAllTypes}, {10, inf, false, 0, kAllTypes},
                           {200, 10, true, nan, kAllTypes}, {200, 10, false, 0, 0},
                           {200, 10, false, 0, 0x30}};
  for (const IkRequest& r : bad) {
    const IkResult got = solve_nearest_fast(arm, r, cur, kAllTypes);
    EXPECT_EQ(got.status, IkStatus::InvalidInput);
    for (int j = 0; j < kJointCount; ++j) EXPECT_EQ(got.q.rad[j], cur.rad[j]);
  }
  Joints bad_cur = cur;
  bad_cur.rad[2] = nan;
  EXPECT_EQ(solve_nearest_fast(arm, {200, 10, false, 0, kAllTypes}, bad_cur).status,
            IkStatus::InvalidInput);
  const IkResult far = solve_nearest_fast(arm, {400, 0, false, 0, kAllTypes}, cur);
  EXPECT_EQ(far.status, IkStatus::Unreachable);
  for (int j = 0; j < kJointCount; ++j) EXPECT_EQ(far.q.rad[j], cur.rad[j]);
}

TEST(FastSelect, AStretchedOrFoldedStartIsHandled) {
  // The kernel boots at all zeros: theta2 = 0, the edge of the table and of both elbows.
  const ArmModel& arm = default_arm();
  const Joints zero = {{0, 0, 0, 0}};
  const float targets[][2] = {{250, 40}, {200, 100}, {260, -50}, {180, 60}, {230, 0}, {349, 1}};
  for (const auto& t : targets) {
    const IkRequest req = {t[0], t[1], false, 0.0f, kAllTypes};
    const IkResult got = solve_nearest_fast(arm, req, zero, type_bit(classify(zero)));
    IkRequest same = req;  // the type kept, as the kernel asks
    same.allowed = type_bit(classify(zero));
    const IkResult want = solve_nearest_global(arm, same, zero);
    ASSERT_EQ(want.status, IkStatus::Ok);
    EXPECT_EQ(got.type, want.type);
    ASSERT_EQ(got.status, IkStatus::Ok) << t[0] << "," << t[1];
    EXPECT_LT(xy_error_mm(arm, got.q, t[0], t[1]), 0.1f);
    // The optimum hugs a joint limit here, where the cost climbs steeply (measured: within
    // 0.1 rad of the exact selector for these six).
    EXPECT_LT(joint_distance(got.q, zero), joint_distance(want.q, zero) + 0.12f);
  }
}

TEST(FastSelect, SmallMovesTakeTheLocalPathAndMatchTheExactOptimum) {
  const ArmModel& arm = default_arm();
  Rng rng(25);
  int compared = 0, local = 0, beyond = 0, flips = 0;
  std::vector<float> excess;
  for (int i = 0; i < 2000; ++i) {
    const Joints cur = random_joints(arm, &rng);
    const Pose p = forward(arm, cur);
    const IkRequest req = {p.x_mm + rng.range(-5, 5), p.y_mm + rng.range(-5, 5), false, 0.0f,
                           type_bit(classify(cur))};
    const IkResult want = solve_nearest_global(arm, req, cur);
    const IkResult got = solve_nearest_fast(arm, req, cur);
    ASSERT_EQ(got.status, want.status);
    if (want.status != IkStatus::Ok) continue;
    ++compared;
    local += fast_ik_stats().last_evals == 0;
    const float ex = joint_distance(got.q, cur) - joint_distance(want.q, cur);
    excess.push_back(ex);
    beyond += ex > 0.02f;
    flips += ex > 0.5f;
  }
  std::sort(excess.begin(), excess.end());
  printf("small moves: %d compared, %d by the local path, excess median %.5f p99 %.4f, %d beyond "
         "0.02 rad, %d beyond 0.5\n", compared, local, excess[excess.size() / 2],
         excess[excess.size() * 99 / 100], beyond, flips);
  EXPECT_GT(compared, 1500);
  EXPECT_GT(local, compared * 3 / 4);
  EXPECT_LT(excess[excess.size() / 2], 1e-3f);
  EXPECT_LT(beyond, compared / 40);
  // Measured: one of 1977, a start with theta1 and theta3 both within 2 deg of their limits
  // where the exact optimum sits on both limits at once, inside the 3e-4 rad margin this
  // selector keeps: it takes another configuration of the type instead.
  EXPECT_LE(flips, 1);
}

namespace {
int g_polls = 0, g_abort_after = -1;
bool count_polls() {
  ++g_polls;
  return g_abort_after >= 0 && g_polls > g_abort_after;
}
}  // namespace

TEST(FastSelect, AStopRequestEndsTheSlowSearchesAndNothingMoves) {
  const ArmModel& arm = default_arm();
  const Joints cur = {{0.3f, 0.6f, -0.4f, 0.1f}};
  const IkRequest far = {-180.0f, -160.0f, false, 0.0f, kAllTypes};  // RL only: infeasible
  set_ik_abort_poll(count_polls);
  // Polled often enough: many times over one full global search.
  g_polls = 0;
  g_abort_after = -1;
  const IkResult full = solve_nearest_global(arm, far, cur);
  EXPECT_EQ(full.status, IkStatus::Ok);
  const int polls = g_polls;
  EXPECT_GT(polls, 10);
  // Asked to stop part way: Aborted, the current pose, for the exact and the fast selector
  // (whose type check is the slow part: the current type is infeasible there).
  g_polls = 0;
  g_abort_after = polls / 3;
  const IkResult a = solve_nearest_global(arm, far, cur);
  EXPECT_EQ(a.status, IkStatus::Aborted);
  for (int j = 0; j < kJointCount; ++j) EXPECT_EQ(a.q.rad[j], cur.rad[j]);
  const TypeMask own = type_bit(classify(cur));
  IkRequest only_own = far;
  only_own.allowed = own;
  set_ik_abort_poll(nullptr);
  ASSERT_NE(solve_nearest_global(arm, only_own, cur).status, IkStatus::Ok);  // a type change
  set_ik_abort_poll(count_polls);
  g_polls = 0;
  g_abort_after = 0;
  const IkResult b = solve_nearest_fast(arm, far, cur, own);
  EXPECT_EQ(b.status, IkStatus::Aborted);
  for (int j = 0; j < kJointCount; ++j) EXPECT_EQ(b.q.rad[j], cur.rad[j]);
  // No poll: the same request is answered.
  set_ik_abort_poll(nullptr);
  EXPECT_EQ(solve_nearest_fast(arm, far, cur, own).status, IkStatus::Ok);
}
