// held_psi_run_fast: a line's points at the current psi, one precise fixed-point evaluation
// each, psi slid where a limit or the reach forbids it (no search: the selector's state kept).
#pragma GCC optimize("O3")
#include "kinematics/ik_fast.h"
#include "kinematics/kin_internal.h"

namespace redarm {
namespace kin {

namespace {

constexpr float kQ22 = 64.0f * 65536.0f;  // 1/64 mm with 16 bits of fraction for the steps
constexpr float kBamQ12 = 65536.0f / (2.0f * 3.14159265f) * 4096.0f;
constexpr uint8_t kPollEvery = 4;  // points (about 0.3 ms on the AVR)

constexpr int16_t kSlideInsideBam = 2;    // a slid joint ends this far inside its limit
constexpr int32_t kSlideMaxBam = 1024;    // 0.1 rad of psi a point: beyond, the selector's job
constexpr uint8_t kSlideSteps = 3;

// Widens the psi move *d to bring v inside [lo, hi] on the linear model (rate per 128 of
// psi); nothing when v is inside already; *ok false when the rate cannot do it.
void move_inside(int16_t v, int16_t lo, int16_t hi, int16_t rate, int32_t* d, bool* ok) {
  int32_t need;
  if (v < lo) need = (int32_t)lo - v + kSlideInsideBam;
  else if (v > hi) need = (int32_t)hi - v - kSlideInsideBam;
  else return;
  if (rate == 0) {
    *ok = false;
    return;
  }
  const int32_t m = need * 128 / rate;
  if (*d != 0 && (m < 0) != (*d < 0)) {  // two joints pull apart
    *ok = false;
    return;
  }
  if (m < 0 ? m < *d : m > *d) *d = m;
}

// Held psi leaves a joint (or theta3's sign) just outside: psi slid by Newton steps on the
// joints' linear model (their rates at the solve, ik_fast_rates.cpp) until they keep their
// limits, as the selector's nearest solution of the type does along a limit (its search is
// some 20,000 cycles a point on the AVR, this about 3,000). True with *c the feasible solve.
bool slide(const fast::FxArm& a, const fast::Target& t, uint8_t e, fast::Cand* c) {
  using fast::Bam;
  // theta3's sign: the type's (bit 0 of the allowed type: theta3 < 0).
  const bool neg3 = (t.allowed & 0xA) != 0;  // RL or LL
  int32_t total = 0;
  for (uint8_t step = 0; step < kSlideSteps; ++step) {
    int16_t rate[4];
    fast::rates_at(a, t, *c, rate);
    int32_t d = 0;
    bool ok = true;
    for (uint8_t j = 0; j < (t.has_phi ? 4 : 3) && ok; ++j)
      move_inside((int16_t)c->q[j], a.lo[j], a.hi[j], rate[j], &d, &ok);
    if (ok) move_inside((int16_t)c->q[2], neg3 ? -32768 : 0, neg3 ? -1 : 32767, rate[2], &d, &ok);
    total += d;
    if (!ok || d == 0 || total > kSlideMaxBam || total < -kSlideMaxBam) return false;
    fast::Cand r[2];
    fast::evaluate(a, t, (Bam)(c->psi + d), (uint8_t)(1u << e), r);
    if (r[e].violation == fast::kNoCost) return false;  // out of reach there
    *c = r[e];
    if (r[e].cost != fast::kNoCost) return true;
  }
  return false;
}

// Held psi leaves |P2| outside the elbow's bounds (the edge of reach, or theta2 past its
// limit): psi where |P2|^2 is at the bound, the one nearest the held psi (closed form, the
// coarse acos), stepped inside until reached, then slid onto the joints' limits if need be.
// True with *c the feasible solve.
bool slide_to_reach(const fast::FxArm& a, fast::Target* t, uint8_t e, fast::Cand* c) {
  using fast::Bam;
  int16_t px, py;
  fast::p2_at(a, *t, t->psi_cur, &px, &py);
  const bool beyond = fx::mul_s16_s16(px, px) + fx::mul_s16_s16(py, py) > a.r2_hi[e];
  fast::set_wrist_polar(t);  // psi_at_r2's, of the point itself (the run steps wx, wy only)
  Bam at[2];
  const uint8_t n = fast::psi_at_r2(a, *t, beyond ? a.r2_hi[e] : a.r2_lo[e], at);
  if (n == 0) return false;
  Bam psi = at[0];
  if (n == 2 && fast::bam_distance(at[1], t->psi_cur) < fast::bam_distance(at[0], t->psi_cur))
    psi = at[1];
  const int16_t off = (int16_t)(Bam)(psi - t->psi_cur);
  if (off > kSlideMaxBam || off < -kSlideMaxBam) return false;
  // Inside is toward the held psi's side or away from it: the side where |P2|^2 moves back
  // within the bound, found by trying both, a few binary angles at a time.
  for (Bam step = 4; step <= 64; step = (Bam)(step * 2)) {
    for (int8_t sgn = -1; sgn <= 1; sgn += 2) {
      fast::Cand r[2];
      fast::evaluate(a, *t, (Bam)(psi + sgn * (int16_t)step), (uint8_t)(1u << e), r);
      if (r[e].violation == fast::kNoCost) continue;
      *c = r[e];
      return r[e].cost != fast::kNoCost || slide(a, *t, e, c);
    }
  }
  return false;
}

bool finite_line(const LinePoints& l) {
  using detail::finite_f;
  return finite_f(l.x0_mm) && finite_f(l.y0_mm) && finite_f(l.x1_mm) && finite_f(l.y1_mm) &&
         (!l.has_phi || (finite_f(l.phi0_rad) && finite_f(l.dphi_rad)));
}

}  // namespace

IkStatus held_psi_run_fast(const ArmModel& arm, const LinePoints& line, uint16_t first,
                           const Joints& current, SolutionType type, uint16_t* next_k,
                           Joints* reached) {
  using fast::Bam;
  *next_k = first;
  *reached = current;
  const fast::FxArm& a = fast::prepared_arm(arm);
  if (!a.usable || (uint8_t)type > (uint8_t)SolutionType::LL || !finite_line(line) ||
      line.n == 0 || first == 0 || first > line.n)
    return IkStatus::InvalidInput;
  const float inv_n = 1.0f / line.n, s0 = first * inv_n;
  const float dx = line.x1_mm - line.x0_mm, dy = line.y1_mm - line.y0_mm;
  // The first point as the float selector's request: current's binary angles, psi, limits.
  IkRequest req = {line.x0_mm + dx * s0, line.y0_mm + dy * s0, line.has_phi,
                   line.phi0_rad + line.dphi_rad * s0, type_bit(type)};
  fast::Target t;
  if (!fast::prepare_target(a, arm, req, current, &t)) {
    bool finite = true;
    for (int i = 0; i < kJointCount; ++i) finite = finite && detail::finite_f(current.rad[i]);
    return finite ? IkStatus::Unreachable : IkStatus::InvalidInput;
  }
  // The tool in 1/64 mm << 16 and phi in binary angles << 12, stepped by additions.
  int32_t x = (int32_t)(req.x_mm * kQ22), y = (int32_t)(req.y_mm * kQ22);
  const int32_t sx = (int32_t)(dx * inv_n * kQ22), sy = (int32_t)(dy * inv_n * kQ22);
  int32_t phi = (int32_t)(int16_t)t.phi * 4096;
  const int32_t sphi = line.has_phi ? (int32_t)(line.dphi_rad * inv_n * kBamQ12) : 0;
  const int16_t l4 = line.has_phi ? (int16_t)(arm.link_mm[3] * 64.0f + 0.5f) : 0;
  const int32_t reach2 = (a.reach_q6 + 64) * (a.reach_q6 + 64);
  const uint8_t e = (type == SolutionType::LR || type == SolutionType::LL) ? 1 : 0;
  fast::Cand last;
  bool any = false;
  uint16_t k = first;
  IkStatus st = IkStatus::Ok;
  for (; k <= line.n; ++k, x += sx, y += sy, phi += sphi) {
    if ((uint8_t)(k - first) % kPollEvery == kPollEvery - 1 && ik_abort_requested()) {
      st = IkStatus::Aborted;
      break;
    }
    int16_t wx = (int16_t)(x >> 16), wy = (int16_t)(y >> 16);
    if (l4) {  // the wrist: the tool less l4 along phi
      t.phi = (Bam)(phi >> 12);
      const fx::SinCos u = fx::sincos_q15(t.phi);
      wx = (int16_t)(wx - fast::shr15(fx::mul_s16_s16(l4, u.c)));
      wy = (int16_t)(wy - fast::shr15(fx::mul_s16_s16(l4, u.s)));
    } else if (line.has_phi) {
      t.phi = (Bam)(phi >> 12);
    }
    if (fx::mul_s16_s16(wx, wx) + fx::mul_s16_s16(wy, wy) > reach2) {
      st = IkStatus::Unreachable;
      break;
    }
    t.wx = wx;
    t.wy = wy;
    fast::Cand c[2];
    fast::evaluate(a, t, t.psi_cur, (uint8_t)(1u << e), c);
    if (c[e].cost == fast::kNoCost) {
      const bool reached = c[e].violation != fast::kNoCost;
      if (reached ? !slide(a, t, e, &c[e]) : !slide_to_reach(a, &t, e, &c[e])) {
        st = reached ? IkStatus::OutOfLimits : IkStatus::Unreachable;
        break;
      }
      t.psi_cur = c[e].psi;  // held from here on
    }
    last = c[e];
    any = true;
  }
  *next_k = k;
  if (any) {
    IkResult r;
    if (!fast::emit(a, req, current, t, last, &r)) return IkStatus::OutOfLimits;  // never seen
    *reached = r.q;
  }
  return st;
}

}  // namespace kin
}  // namespace redarm
