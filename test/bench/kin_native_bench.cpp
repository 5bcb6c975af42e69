// Native timings of the C++ kinematics (a benchmark, not a test): `make bench-kin-native`.
#include <stdio.h>
#include <time.h>

#include "kinematics/kinematics.h"

using namespace redarm::kin;

namespace {

double now_s() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);  // CPU time: the machine is shared
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

struct Rng {
  unsigned s = 12345;
  float next() {
    s = s * 1664525u + 1013904223u;
    return (float)(s >> 8) / 16777216.0f;
  }
};

volatile float g_sink;  // keeps the optimiser from dropping the work

constexpr int kTargets = 1024;
float tx[kTargets], ty[kTargets];
Joints qs[kTargets];

// Seconds per call: the best of many short passes, so that other jobs on a shared machine
// (which only ever add time) drop out.
template <typename F>
double best_of(int reps, int calls, F f) {
  double best = 1e30;
  reps *= 10;
  calls /= 10;
  if (calls < 1) calls = 1;
  for (int r = 0; r < reps; ++r) {
    const double t0 = now_s();
    for (int i = 0; i < calls; ++i) f(i);
    const double dt = (now_s() - t0) / calls;
    if (dt < best) best = dt;
  }
  return best;
}

}  // namespace

int main() {
  const ArmModel& arm = default_arm();
  Rng rng;
  for (int i = 0; i < kTargets; ++i) {
    for (int j = 0; j < 4; ++j) qs[i].rad[j] = arm.min_rad[j] + (arm.max_rad[j] - arm.min_rad[j]) * rng.next();
    const Pose p = forward(arm, qs[i]);
    tx[i] = p.x_mm, ty[i] = p.y_mm;
  }
  static Solution sols[720];
  long total_solutions = 0;
  for (int i = 0; i < kTargets; ++i) total_solutions += solve_sampled(arm, tx[i], ty[i], 360, sols, 720);

  const double fk = best_of(10, 100000, [&](int i) { g_sink = forward(arm, qs[i & (kTargets - 1)]).x_mm; });
  const double ik = best_of(10, 5000, [&](int i) {
    const int k = i & (kTargets - 1);
    g_sink = (float)solve_sampled(arm, tx[k], ty[k], 360, sols, 720);
  });
  const double iv = best_of(10, 5000, [&](int i) {
    PsiIntervals out;
    const int k = i & (kTargets - 1);
    g_sink = (float)feasible_psi(arm, tx[k], ty[k], &out);
  });
  // Tracking: a 1 mm step from a configuration (the kernel's Cartesian interpolation).
  const double near_fast = best_of(10, 5000, [&](int i) {
    const int k = i & (kTargets - 1);
    const IkRequest req = {tx[k] + 1.0f, ty[k], false, 0.0f, kAllTypes};
    g_sink = solve_nearest(arm, req, qs[k]).q.rad[0];
  });
  // Lines of 1 mm steps, each from the previous result (the kernel's interpolation).
  Joints line_q[kTargets];
  for (int i = 0; i < kTargets; ++i) line_q[i] = qs[i];
  int line_k[kTargets] = {0};
  const double track = best_of(10, 5000, [&](int i) {
    const int k = i & (kTargets - 1);
    const float d = 1.0f + (float)(line_k[k]++ % 40);  // 40 steps, then start again
    if (d == 1.0f) line_q[k] = qs[k];
    const IkRequest req = {tx[k] + 0.6f * d, ty[k] + 0.8f * d, false, 0.0f, kAllTypes};
    const IkResult r = solve_track(arm, req, line_q[k]);
    if (r.status == IkStatus::Ok) line_q[k] = r.q;
    g_sink = r.q.rad[0];
  });
  // A far target from an unrelated configuration: the global path.
  const double near_far = best_of(10, 2000, [&](int i) {
    const int k = i & (kTargets - 1);
    const IkRequest req = {tx[k], ty[k], false, 0.0f, kAllTypes};
    g_sink = solve_nearest(arm, req, qs[(k + 1) & (kTargets - 1)]).q.rad[0];
  });
  printf("C++ native kinematics (float, g++ -O2), best of several passes:\n");
  printf("  forward (one configuration)                 %8.1f ns\n", fk * 1e9);
  printf("  solve_sampled K=360, all solutions          %8.2f us  (%.0f solutions per target)\n",
         ik * 1e6, (double)total_solutions / kTargets);
  printf("  feasible_psi (closed-form intervals)        %8.2f us\n", iv * 1e6);
  printf("  solve_nearest, 1 mm step (fast path)        %8.2f us\n", near_fast * 1e6);
  printf("  solve_nearest, far target (global search)   %8.2f us\n", near_far * 1e6);
  printf("  solve_track, lines of 1 mm steps            %8.2f us\n", track * 1e6);
  return 0;
}
