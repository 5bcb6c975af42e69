// held_psi_run_fast against the float two-link solve at the same psi, point by point.
#include <gtest/gtest.h>
#include <stdio.h>

#include <limits>

#include "kin_test_util.h"

using namespace kintest;

namespace {

// The float answer at point k: link 3 at cur's psi, the elbow of `type`, theta4 as the fast
// selector's (phi - psi, else kept).
bool float_held(const ArmModel& arm, const LinePoints& l, uint16_t k, const Joints& cur,
                SolutionType type, Joints* q) {
  const float s = (float)k / l.n, psi = cur.rad[0] + cur.rad[1] + cur.rad[2];
  const float phi = l.phi0_rad + l.dphi_rad * s;
  const Elbow e = (type == SolutionType::LR || type == SolutionType::LL) ? Elbow::L : Elbow::R;
  float x = l.x0_mm + (l.x1_mm - l.x0_mm) * s, y = l.y0_mm + (l.y1_mm - l.y0_mm) * s;
  if (l.has_phi) {
    x -= arm.link_mm[3] * cosf(phi);
    y -= arm.link_mm[3] * sinf(phi);
  }
  if (!solve_at_psi(arm, x, y, psi, e, q)) return false;
  q->rad[3] = l.has_phi ? wrap_angle(phi - psi) : cur.rad[3];
  return within_limits(arm, *q) && classify(*q) == type;
}

// Within the fixed point's margins of a limit of theta1..3 (theta4 too with phi), of where the
// type changes (theta2 or theta3 at 0), or of the reach: |P2| within 0.02 mm of l1 + l2 is
// theta2 within 0.03 rad of 0.
bool at_an_edge(const ArmModel& arm, const Joints& q, bool has_phi) {
  float edge = fminf(fabsf(q.rad[1]) * (2e-3f / 0.03f), fabsf(q.rad[2]));
  for (int j = 0; j < (has_phi ? 4 : 3); ++j)
    edge = fminf(edge, fminf(fabsf(q.rad[j] - arm.min_rad[j]), fabsf(q.rad[j] - arm.max_rad[j])));
  return edge < 2e-3f;
}

int g_polls = 0;
bool stop_at_the_third_poll() { return ++g_polls >= 3; }

}  // namespace

TEST(FastHeld, RunsOfPointsAgreeWithTheFloatSolveAndSlideAlongLimits) {
  const ArmModel& arm = default_arm();
  Rng rng(77);
  int lines = 0, whole = 0, slid = 0, shorter = 0;
  float worst = 0, worst_mm = 0;
  for (int i = 0; i < 4000; ++i) {
    const bool has_phi = i % 2 == 1;
    const Joints cur = random_joints(arm, &rng, has_phi);
    const Pose a = forward(arm, cur), b = forward(arm, random_joints(arm, &rng, true));
    // Up to 80 mm toward a random point: the held psi reaches all of it often, not always.
    const float f = fminf(1.0f, 80.0f / fmaxf(hypotf(b.x_mm - a.x_mm, b.y_mm - a.y_mm), 1.0f));
    const LinePoints l = {a.x_mm, a.y_mm, a.x_mm + (b.x_mm - a.x_mm) * f,
                          a.y_mm + (b.y_mm - a.y_mm) * f, has_phi, a.phi_rad,
                          has_phi ? rng.range(-0.3f, 0.3f) : 0.0f, 80};
    const SolutionType type = classify(cur);
    uint16_t next;
    Joints got;
    const IkStatus st = held_psi_run_fast(arm, l, 1, cur, type, &next, &got);
    ASSERT_NE(st, IkStatus::InvalidInput);
    ASSERT_EQ(st == IkStatus::Ok, next == l.n + 1);
    ++lines;
    whole += st == IkStatus::Ok;
    // The float solve at the held psi reaches no farther, but where its last point lies
    // within the fixed point's margins of an edge; farther when psi slid along a limit.
    uint16_t k_float = 1;
    Joints want;
    while (k_float <= l.n && float_held(arm, l, k_float, cur, type, &want)) ++k_float;
    if (next < k_float) {
      float_held(arm, l, next, cur, type, &want);
      shorter += !at_an_edge(arm, want, has_phi);
    }
    slid += next > k_float;
    if (next == 1) {
      for (int j = 0; j < kJointCount; ++j) EXPECT_EQ(got.rad[j], cur.rad[j]);
      continue;
    }
    EXPECT_TRUE(within_limits(arm, got));
    EXPECT_EQ(classify(got), type);
    const float s = (float)(next - 1) / l.n;
    const Pose p = forward(arm, got);
    worst_mm = fmaxf(worst_mm, hypotf(p.x_mm - (l.x0_mm + (l.x1_mm - l.x0_mm) * s),
                                      p.y_mm - (l.y0_mm + (l.y1_mm - l.y0_mm) * s)));
    if (has_phi) {
      EXPECT_NEAR(wrap_angle(p.phi_rad - (l.phi0_rad + l.dphi_rad * s)), 0.0f, 3e-4f);
    }
    // Against the float solve at the answer's own psi: theta2 turns by r dr / (l1 l2 sin
    // theta2) for a change dr of |P2|, and positions in 1/64 mm (P2 within about 0.02 mm)
    // make that some 3e-4 rad / |sin theta2|.
    Joints ref = got;
    const LinePoints at = {l.x0_mm + (l.x1_mm - l.x0_mm) * s, l.y0_mm + (l.y1_mm - l.y0_mm) * s,
                           0, 0, has_phi, l.phi0_rad + l.dphi_rad * s, 0, 1};
    if (float_held(arm, at, 0, got, type, &ref)) {
      float d = 0;
      for (int j = 0; j < kJointCount; ++j) d = fmaxf(d, fabsf(wrap_angle(got.rad[j] - ref.rad[j])));
      worst = fmaxf(worst, d * fabsf(sinf(ref.rad[1])));
    }
  }
  printf("held psi runs: %d lines (%d whole, %d slid past the held psi's reach, %d shorter); "
         "worst joint %.2e rad times |sin theta2|, tool %.3f mm\n", lines, whole, slid, shorter,
         worst, worst_mm);
  EXPECT_GT(whole, 1000);
  EXPECT_GT(slid, 200);
  EXPECT_LE(shorter, lines / 1000);
  EXPECT_LT(worst, 1e-3f);
  EXPECT_LT(worst_mm, 0.1f);
}

TEST(FastHeld, PointByPointAlongALimitTheJointsMoveSmoothly) {
  // A line whose held psi drives theta1 into its limit early: each point from the last, as
  // the kernel's segments take it (a run of one point), psi slides and theta1 stays on its
  // limit; where even that fails the kernel asks the selector (not here).
  const ArmModel& arm = default_arm();
  Rng rng(5);
  int lines = 0, slides = 0;
  float worst_step = -1, worst_edge = 0;
  int slid_points = 0;
  for (int i = 0; i < 400 && lines < 40; ++i) {
    Joints q = random_joints(arm, &rng);
    q.rad[0] = arm.max_rad[0] - 0.01f;
    const Pose a = forward(arm, q);
    // 60 mm across joint 1's radius: the way theta1 turns toward its limit
    const float ang = atan2f(a.y_mm, a.x_mm) + kPiF / 2;
    const LinePoints l = {a.x_mm, a.y_mm, a.x_mm + 60 * cosf(ang), a.y_mm + 60 * sinf(ang),
                          false, 0, 0, 60};
    const SolutionType type = classify(q);
    uint16_t k_float = 1;
    Joints want;
    while (k_float <= l.n && float_held(arm, l, k_float, q, type, &want)) ++k_float;
    if (k_float > l.n) continue;  // held psi reached it all: no slide here
    uint16_t k = 1;
    for (; k <= l.n; ++k) {
      uint16_t next;
      Joints got;
      const float s = (float)k / l.n;
      const float x = l.x0_mm + (l.x1_mm - l.x0_mm) * s, y = l.y0_mm + (l.y1_mm - l.y0_mm) * s;
      const LinePoints one = {x, y, x, y, false, 0, 0, 1};  // point k alone, from the last
      if (held_psi_run_fast(arm, one, 1, q, type, &next, &got) != IkStatus::Ok) break;
      // Where held psi fails, psi slides just far enough: the joint at fault ends on its limit
      // (5 binary angles inside, and the linear model's error: 0.0013 rad at most), so psi
      // moves about as far as the least joint motion's does (the float selector's exact
      // answer, with theta1 right on the float limit: 0.019 rad of psi apart at most).
      Joints held;
      const LinePoints at = {x, y, 0, 0, false, 0, 0, 1};
      if (!float_held(arm, at, 0, q, type, &held)) {
        float edge = fabsf(got.rad[2]);  // theta3 = 0 bounds the type too
        for (int j = 0; j < 3; ++j)
          edge = fminf(edge, fminf(fabsf(got.rad[j] - arm.min_rad[j]), fabsf(got.rad[j] - arm.max_rad[j])));
        // (near full stretch psi slides along the edge of reach instead, and the rates
        // saturate: not there)
        if (fabsf(got.rad[1]) > 0.15f) worst_edge = fmaxf(worst_edge, edge);
        const IkResult least = solve_nearest_global(arm, {x, y, false, 0, type_bit(type)}, q);
        const float psi0 = q.rad[0] + q.rad[1] + q.rad[2];
        if (least.status == IkStatus::Ok)
          worst_step = fmaxf(worst_step, fabsf(wrap_angle(got.rad[0] + got.rad[1] + got.rad[2] - psi0)) -
                                         fabsf(wrap_angle(least.q.rad[0] + least.q.rad[1] + least.q.rad[2] - psi0)));
        ++slid_points;
      }
      EXPECT_TRUE(within_limits(arm, got));
      q = got;
    }
    ++lines;
    slides += k > k_float;
  }
  printf("along theta1's limit: %d lines, %d slid on past the held psi's reach; %d points slid, "
         "each with a joint within %.5f rad of its limit, psi at most %.4f rad farther than the "
         "least motion's\n", lines, slides, slid_points, worst_edge, worst_step);
  EXPECT_GE(lines, 20);
  EXPECT_GT(slides, lines / 2);
  EXPECT_GT(slid_points, 100);
  EXPECT_LT(worst_edge, 0.005f);
  EXPECT_LT(worst_step, 0.03f);
}

TEST(FastHeld, BadInputAStopAndAnUnreachableLineChangeNothing) {
  const ArmModel& arm = default_arm();
  const Joints cur = {{0.3f, 0.4f, -0.2f, 0.1f}};
  const Pose p = forward(arm, cur);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const LinePoints ok = {p.x_mm, p.y_mm, p.x_mm - 20, p.y_mm, false, 0, 0, 20};
  LinePoints bad[] = {ok, ok, ok, ok};
  bad[0].x1_mm = nan;
  bad[1].has_phi = true, bad[1].dphi_rad = nan;
  bad[2].n = 0;
  uint16_t next;
  Joints got;
  for (const LinePoints& l : bad) {
    if (l.n == ok.n && !(l.x1_mm != l.x1_mm) && !l.has_phi) continue;  // bad[3]: the good one
    EXPECT_EQ(held_psi_run_fast(arm, l, 1, cur, SolutionType::RL, &next, &got), IkStatus::InvalidInput);
    for (int j = 0; j < kJointCount; ++j) EXPECT_EQ(got.rad[j], cur.rad[j]);
  }
  EXPECT_EQ(held_psi_run_fast(arm, ok, 21, cur, SolutionType::RL, &next, &got), IkStatus::InvalidInput);
  EXPECT_EQ(held_psi_run_fast(arm, ok, 1, cur, (SolutionType)7, &next, &got), IkStatus::InvalidInput);
  ASSERT_EQ(held_psi_run_fast(arm, ok, 1, cur, SolutionType::RL, &next, &got), IkStatus::Ok);
  EXPECT_EQ(next, 21);
  // The other elbow does not reach the first point at this psi.
  EXPECT_NE(held_psi_run_fast(arm, ok, 1, cur, SolutionType::LL, &next, &got), IkStatus::Ok);
  EXPECT_EQ(next, 1);
  const LinePoints far = {p.x_mm, p.y_mm, 900, 0, false, 0, 0, 50};
  EXPECT_EQ(held_psi_run_fast(arm, far, 1, cur, SolutionType::RL, &next, &got), IkStatus::Unreachable);
  EXPECT_LE(next, 50);
  g_polls = 0;
  set_ik_abort_poll(stop_at_the_third_poll);
  EXPECT_EQ(held_psi_run_fast(arm, ok, 1, cur, SolutionType::RL, &next, &got), IkStatus::Aborted);
  set_ik_abort_poll(nullptr);
  EXPECT_EQ(g_polls, 3);
  EXPECT_EQ(next, 12);  // polled every 4 points: before points 4, 8 and 12
}
