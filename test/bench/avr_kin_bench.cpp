// Cycle counts of the kinematics on the ATmega2560, timed by Timer1 at clk/1 and printed on
// UART0: run on simavr by `make bench-kin-avr` (the kernel-wide benchmark is the sim area's).
#include <math.h>

#include "avr_uart.h"
#include "kinematics/ik_fast.h"
#include "kinematics/kinematics.h"

using namespace redarm::kin;

namespace {

volatile uint16_t g_overflows;
volatile float g_sink;

using avr_uart::print;
using avr_uart::print_num;

uint32_t cycles() {
  const uint8_t sreg = SREG;
  cli();
  const uint16_t lo = TCNT1;
  uint16_t hi = g_overflows;
  if ((TIFR1 & (1 << TOV1)) && lo < 0x8000) ++hi;  // overflow pending, not yet counted
  SREG = sreg;
  return ((uint32_t)hi << 16) | lo;
}

uint32_t g_overhead;

uint32_t g_samples[400];  // of the last Stat, for its median

struct Stat {
  uint32_t sum, max, min;
  uint16_t n, over_budget;
  void add(uint32_t c) {
    if (n < 400) g_samples[n] = c;
    sum += c;
    if (c > max) max = c;
    if (c < min) min = c;
    ++n;
    if (c > 16000) ++over_budget;
  }
};

Stat stat() {
  Stat s = {0, 0, 0xFFFFFFFFu, 0, 0};
  return s;
}

void report(const char* name, const Stat& s) {
  print("bench ");
  print(name);
  print(": mean ");
  print_num((int32_t)(s.sum / s.n));
  print(" min ");
  print_num((int32_t)s.min);
  print(" max ");
  print_num((int32_t)s.max);
  // Median and 90th percentile by counting (n is small).
  const int m = s.n < 400 ? s.n : 400;
  uint32_t median = 0xFFFFFFFFu, p90 = 0xFFFFFFFFu;
  for (int i = 0; i < m; ++i) {
    int below = 0;
    for (int j = 0; j < m; ++j) below += g_samples[j] <= g_samples[i];
    if (2 * below >= m && g_samples[i] < median) median = g_samples[i];
    if (10 * below >= 9 * m && g_samples[i] < p90) p90 = g_samples[i];
  }
  print(" median ");
  print_num((int32_t)median);
  print(" p90 ");
  print_num((int32_t)p90);
  print(" cycles, n=");
  print_num(s.n);
  print(", over 16000: ");
  print_num(s.over_budget);
  print("\n");
}

template <typename F>
uint32_t timed(F f) {
  const uint32_t t0 = cycles();
  f();
  const uint32_t t1 = cycles();
  return t1 - t0 - g_overhead;
}

uint32_t g_lcg = 1;
float uniform() {
  g_lcg = g_lcg * 1664525u + 1013904223u;
  return (float)(g_lcg >> 8) / 16777216.0f;
}

Joints random_joints(const ArmModel& arm) {
  Joints q;
  for (int i = 0; i < 3; ++i) q.rad[i] = arm.min_rad[i] + (arm.max_rad[i] - arm.min_rad[i]) * uniform();
  q.rad[3] = 0.0f;
  return q;
}

typedef IkResult (*Solver)(const ArmModel&, const IkRequest&, const Joints&);

IkResult fast_default(const ArmModel& arm, const IkRequest& req, const Joints& cur) {
  return solve_nearest_fast(arm, req, cur);
}

void lines(const char* name, const ArmModel& arm, Solver solve) {
  g_lcg = 7;  // the same lines for every solver
  Stat s = stat();
  int left = 0;
  for (int line = 0; line < 8; ++line) {
    Joints cur = random_joints(arm);
    const Pose p = forward(arm, cur);
    const float dx = uniform() - 0.5f, dy = uniform() - 0.5f;
    const float norm = sqrt(dx * dx + dy * dy);
    for (int k = 1; k <= 40; ++k) {
      const IkRequest req = {p.x_mm + k * dx / norm, p.y_mm + k * dy / norm, false, 0.0f, kAllTypes};
      IkResult r;
      s.add(timed([&] { r = solve(arm, req, cur); }));
      if (r.status != IkStatus::Ok) {
        ++left;
        break;  // left the workspace: next line
      }
      cur = r.q;
    }
  }
  report(name, s);
  print("  (lines that left the workspace: ");
  print_num(left);
  print(")\n");
}

}  // namespace

ISR(TIMER1_OVF_vect) { g_overflows = g_overflows + 1; }

int main() {
  avr_uart::init();
  TCCR1A = 0;
  TCCR1B = 1 << CS10;  // clk/1
  TIMSK1 = 1 << TOIE1;
  sei();
  g_overhead = 0;
  g_overhead = timed([] {});
  print("avr kinematics bench (ATmega2560, 16 MHz, avr-gcc -Os, avr-libc float)\n");
  const ArmModel& arm = default_arm();
  volatile float a = 0.7f, b = 0.3f;

  Stat s = stat();
  for (int i = 0; i < 8; ++i) s.add(timed([&] { g_sink = sin(a + 0.1f * i); }));
  report("sin", s);
  s = stat();
  for (int i = 0; i < 8; ++i) s.add(timed([&] { g_sink = atan2(a, b + 0.1f * i); }));
  report("atan2", s);
  s = stat();
  for (int i = 0; i < 8; ++i) s.add(timed([&] { g_sink = sqrt(a + i); }));
  report("sqrt", s);

  s = stat();
  for (int i = 0; i < 8; ++i) s.add(timed([&] { g_sink = a * (b + i); }));
  report("add + mul", s);
  s = stat();
  for (int i = 0; i < 8; ++i) s.add(timed([&] { g_sink = a / (b + i); }));
  report("add + div", s);
  s = stat();
  for (int i = 0; i < 8; ++i) s.add(timed([&] { g_sink = a + i; }));
  report("add (and int to float)", s);

  // The fixed-point selector the kernel uses for Cartesian targets, and its parts.
  volatile uint16_t ang = 12345;
  volatile int32_t iy = 123456, ix = -654321;
  s = stat();
  for (int i = 0; i < 8; ++i) s.add(timed([&] { g_sink = fx::sincos_q15((fx::Bam)(ang + 999 * i)).c; }));
  report("fx sincos", s);
  s = stat();
  for (int i = 0; i < 8; ++i) s.add(timed([&] { g_sink = fx::atan2_bam(iy * i, ix + i); }));
  report("fx atan2", s);
  s = stat();
  for (int i = 0; i < 8; ++i) s.add(timed([&] { g_sink = fx::sqrt_u32((uint32_t)(iy * (i + 1))); }));
  report("fx sqrt", s);
  {
    const fast::FxArm& fa = fast::prepared_arm(arm);
    fast::Target t = {};
    t.wx = 200 * 64;
    t.wy = 50 * 64;
    t.allowed = kAllTypes;
    fast::Cand out[2];
    fast::Sample coarse;
    s = stat();
    for (int i = 0; i < 16; ++i) {
      s.add(timed([&] {
        fast::sample(fa, t, (fx::Bam)(ang + 4000u * (unsigned)i), 1, &coarse);
        g_sink = (float)coarse.cost[0];
      }));
    }
    report("fast sample (the search's coarse evaluate), one elbow", s);
    s = stat();
    for (int i = 0; i < 16; ++i) {
      s.add(timed([&] { g_sink = fast::evaluate(fa, t, (fx::Bam)(ang + 4000u * (unsigned)i), 1, out); }));
    }
    report("fast evaluate, one elbow, precise", s);
  }
  // Far targets from random configurations, the kernel's policy (the current type when it
  // can, else any): those that keep the type, then those that needed the type check.
  for (int pass = 0; pass < 2; ++pass) {
    g_lcg = 5;
    s = stat();
    static uint16_t evals[60];
    uint16_t n_evals = 0, other = 0, slow = 0;
    for (int i = 0; i < 60; ++i) {
      const Joints cur = random_joints(arm);
      const Pose p = forward(arm, random_joints(arm));
      const IkRequest req = {p.x_mm, p.y_mm, false, 0.0f, kAllTypes};
      const TypeMask prefer = type_bit(classify(cur));
      const FastIkStats before = fast_ik_stats();
      const uint32_t c = timed([&] { g_sink = solve_nearest_fast(arm, req, cur, prefer).q.rad[0]; });
      const bool checked = fast_ik_stats().type_checks != before.type_checks;
      if (fast_ik_stats().fallbacks != before.fallbacks) {
        ++slow;
      } else if (checked == (pass == 1)) {
        s.add(c);
        evals[n_evals++] = fast_ik_stats().last_evals;
      } else {
        ++other;
      }
    }
    report(pass == 0 ? "solve_nearest_fast far target" : "solve_nearest_fast far target, type check", s);
    uint32_t sum = 0;
    for (uint16_t i = 0; i < n_evals; ++i) sum += evals[i];
    print("  evaluations per call: mean ");
    print_num((int32_t)(n_evals ? sum / n_evals : 0));
    print(pass == 0 ? "; calls with a type check: " : "; calls without: ");
    print_num(other);
    print("; calls that ended in solve_nearest: ");
    print_num(slow);
    print(" of 60\n");
  }

  s = stat();
  for (int i = 0; i < 16; ++i) {
    const Joints q = random_joints(arm);
    s.add(timed([&] { g_sink = forward(arm, q).x_mm; }));
  }
  report("forward", s);

  s = stat();
  for (int i = 0; i < 16; ++i) {
    const Joints q = random_joints(arm);
    const Pose p = forward(arm, q);
    const float psi = q.rad[0] + q.rad[1] + q.rad[2];
    Joints out;
    s.add(timed([&] { g_sink = solve_at_psi(arm, p.x_mm, p.y_mm, psi, Elbow::R, &out); }));
  }
  report("solve_at_psi", s);

  s = stat();
  for (int i = 0; i < 16; ++i) {
    const Joints q = random_joints(arm);
    float j[3][kJointCount];
    s.add(timed([&] {
      jacobian(arm, q, j);
      g_sink = j[0][0];
    }));
  }
  report("jacobian", s);

  // The kernel's use: Cartesian lines of 1 mm steps, each solved from the previous result.
  lines("solve_track 1 mm steps", arm, solve_track);
  lines("solve_nearest 1 mm steps", arm, solve_nearest);
  lines("solve_nearest_fast 1 mm steps", arm, fast_default);

  s = stat();
  for (int i = 0; i < 8; ++i) {
    const Joints cur = random_joints(arm);
    const Pose p = forward(arm, random_joints(arm));
    const IkRequest req = {p.x_mm, p.y_mm, false, 0.0f, kAllTypes};
    s.add(timed([&] { g_sink = solve_nearest(arm, req, cur).q.rad[0]; }));
  }
  report("solve_nearest far target", s);

  s = stat();
  for (int i = 0; i < 8; ++i) {
    const Pose p = forward(arm, random_joints(arm));
    PsiIntervals iv;
    s.add(timed([&] { g_sink = (float)feasible_psi(arm, p.x_mm, p.y_mm, &iv); }));
  }
  report("feasible_psi", s);
  s = stat();
  for (int i = 0; i < 16; ++i) {
    const Pose p = forward(arm, random_joints(arm));
    TypeMask types;
    s.add(timed([&] { g_sink = (float)feasible_types_fast(arm, p.x_mm, p.y_mm, &types); }));
  }
  report("feasible_types_fast", s);

  s = stat();
  static Solution sols[80];
  for (int i = 0; i < 2; ++i) {
    const Pose p = forward(arm, random_joints(arm));
    s.add(timed([&] { g_sink = (float)solve_sampled(arm, p.x_mm, p.y_mm, 360, sols, 80); }));
  }
  report("solve_sampled K=360", s);
  print("done\n");
  avr_uart::finish();
  return 0;
}
