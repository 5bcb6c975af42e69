// The fixed-point selector's last step: the sampled best, moved along the self-motion to the
// least sum |dtheta| of a linear model of the joints (their rates from the Jacobian): the
// optimum mostly lies where a joint stays put or meets its limit, which sampling only nears.
#pragma GCC optimize("O3")
#include "kinematics/ik_fast.h"

namespace redarm {
namespace kin {
namespace fast {

namespace {

constexpr int16_t kProbeBam = 64;    // rates are per 2 kProbeBam of psi (once a difference)
constexpr int16_t kTrustBam = 1024;  // how far (about 0.1 rad of psi) the model is trusted
constexpr uint32_t kLocalTrustBam = 2086;     // 0.2 rad: the local path's reach (as solve_nearest's)
constexpr uint16_t kLocalMinTheta2Bam = 2086;  // |theta2| below 0.2 rad: nearly stretched

// n / d for a quotient known to be below 2^11, bit by bit: a few times cheaper on the AVR
// than its 32-bit division (600 cycles).
uint16_t quotient_below_2048(uint32_t n, uint16_t d) {
  uint32_t dd = (uint32_t)d << 10;
  uint16_t q = 0;
  for (uint8_t bit = 0; bit < 11; ++bit) {
    q = (uint16_t)(q << 1);
    if (n >= dd) {
      n -= dd;
      q |= 1;
    }
    dd >>= 1;
  }
  return q;
}

// Where along x (psi - best, in binary angle) value + rate * x / (2 kProbe) reaches target;
// kTrustBam + 1 when never within the trusted reach in that direction.
int16_t reach_at(int16_t value, int16_t rate, int16_t target, bool forward) {
  const int32_t gap = (int32_t)target - value;
  const int16_t r = forward ? rate : (int16_t)-rate;
  if (r == 0 || (gap > 0) != (r > 0)) return kTrustBam + 1;
  // |gap| * 2 kProbe / |r| > kTrust, without the division.
  const uint16_t ag = (uint16_t)(gap < 0 ? -gap : gap), ar = (uint16_t)(r < 0 ? -r : r);
  static_assert(kTrustBam == 8 * 2 * kProbeBam, "the test below is ag / ar > kTrust / 2 kProbe");
  if (ar < 0x2000 && ag > (uint16_t)(ar << 3)) return kTrustBam + 1;
  return (int16_t)quotient_below_2048((uint32_t)ag * (2 * kProbeBam), ar);  // at most kTrust
}

}  // namespace

void rates_at(const FxArm& a, const Target& t, const Cand& c, int16_t rate[4]) {
  // theta1' = (v . L2) / (P1 x L2), theta2' = -(v . P2) / (P1 x L2), where v = dP2/dpsi =
  // l3 (sin psi, -cos psi) and L2 = P2 - P1 (Cramer's rule on the two-link Jacobian).
  const fx::SinCos s1 = fx::sincos_q15(c.q[0]);
  const int16_t px = c.px, py = c.py;
  const int16_t vx = (int16_t)(t.wy - py), vy = (int16_t)(px - t.wx);  // W - P2 = l3 e(psi), turned
  const int16_t p1x = shr15((int32_t)a.l1 * s1.c), p1y = shr15((int32_t)a.l1 * s1.s);
  const int16_t lx = (int16_t)(px - p1x), ly = (int16_t)(py - p1y);
  const fx::Divisor d = fx::divisor_of((int32_t)p1x * ly - (int32_t)p1y * lx);
  rate[0] = fx::quotient_sat((int32_t)vx * lx + (int32_t)vy * ly, d, 7);
  rate[1] = fx::quotient_sat(-((int32_t)vx * px + (int32_t)vy * py), d, 7);
  rate[2] = (int16_t)(2 * kProbeBam - rate[0] - rate[1]);  // the three sum to psi
  rate[3] = t.has_phi ? (int16_t)(-2 * kProbeBam) : 0;     // theta4 = phi - psi
}

bool polish(const FxArm& a, const Target& t, Cand* best) {
  const uint8_t e = (best->type & 2) ? 1 : 0, m = (uint8_t)(1u << e);
  const uint8_t joints = t.has_phi ? 4 : 3;
  int16_t rate[4], q[4], d[4];
  rates_at(a, t, *best, rate);
  int32_t slope = 0;  // of the model's cost toward +x, per 2 kProbe
  for (uint8_t i = 0; i < 4; ++i) {
    q[i] = (int16_t)best->q[i];
    d[i] = (int16_t)(Bam)(best->q[i] - t.cur[i]);
    if (i < joints) slope += d[i] > 0 ? rate[i] : d[i] < 0 ? -rate[i] : (rate[i] < 0 ? -rate[i] : rate[i]);
  }
  // Downhill: toward -x when the cost rises with x. Walk the model's events in that
  // direction: a joint reaching its current value (the slope rises by twice its rate) or a
  // limit or theta3 = 0 (the type's edge: stop).
  const bool forward = slope < 0;
  int16_t stop = kTrustBam;
  const bool r3 = !(best->type & 1);  // theta3 >= 0 wanted
  for (uint8_t i = 0; i < joints; ++i) {  // only the limit it moves toward
    const int16_t x = reach_at(q[i], rate[i], (rate[i] > 0) == forward ? a.hi[i] : a.lo[i], forward);
    if (x < stop) stop = x;
  }
  const int16_t x3 = reach_at(q[2], rate[2], r3 ? 0 : -1, forward);
  if (x3 < stop) stop = x3;
  // Breakpoints before the stop, sorted, each with the slope it costs: at joint i's its term
  // turns from falling to rising, so the fall slows by 2 |rate_i|.
  int16_t bp[4];
  int16_t bp_rate[4];
  uint8_t nb = 0;
  for (uint8_t i = 0; i < joints; ++i) {
    const int16_t x = reach_at(q[i], rate[i], (int16_t)t.cur[i], forward);
    if (x <= 0 || x >= stop) continue;
    uint8_t j = nb++;
    for (; j > 0 && bp[j - 1] > x; --j) {
      bp[j] = bp[j - 1];
      bp_rate[j] = bp_rate[j - 1];
    }
    bp[j] = x;
    bp_rate[j] = rate[i] < 0 ? (int16_t)-rate[i] : rate[i];
  }
  int32_t down = forward ? -slope : slope;  // > 0: how fast the cost falls
  int16_t x = stop;
  for (uint8_t k = 0; k < nb; ++k) {
    down -= 2 * (int32_t)bp_rate[k];
    if (down <= 0) {
      x = bp[k];
      break;
    }
  }
  // The model is linear and a limit is a hard edge: when its step lands just outside, back
  // off a little (the joints curve); near the edge of reach, where they curve hard, by half.
  for (uint8_t attempt = 0; attempt < 3 && x > 1; ++attempt) {
    Cand r[2];
    evaluate(a, t, (Bam)(best->psi + (forward ? x : -x)), m, true, r);
    if (r[e].cost != kNoCost && r[e].type == best->type) {
      if (r[e].cost >= best->cost) return false;
      *best = r[e];
      return true;
    }
    x = attempt == 0 ? (int16_t)(x - 2 - (x >> 4)) : (int16_t)(x >> 1);
  }
  return false;
}

void polish_twice(const FxArm& a, const Target& t, Cand* best) {
  if (polish(a, t, best)) polish(a, t, best);
}

bool local(const FxArm& a, const Target& t, Cand* out, Cand* held_out) {
  // The current elbow at the held psi.
  const uint8_t e = (int16_t)t.cur[1] < 0 ? 1 : 0;
  const Bam held = held_psi(a, t);
  Cand c[2];
  evaluate(a, t, held, (uint8_t)(1u << e), true, c);
  *held_out = c[e];
  // Far moves cannot end within the proof's reach: no polish for them (it costs 9,000 cycles).
  if (c[e].cost == kNoCost || c[e].cost > 3 * kLocalTrustBam) return false;
  Cand best = c[e];
  polish_twice(a, t, &best);
  // Proof of nearness, as solve_nearest's local path has it: every solution costs at least
  // |dpsi| (the angles sum to psi), so only psi within `cost` of the current one compete,
  // where the linear model is trusted; one of the other elbow moves theta2 across 0, by at
  // least |theta2| (and the model is poor near theta2 = 0 anyway).
  const uint16_t t2 = bam_distance(t.cur[1], 0), off = bam_distance(held, t.psi_cur);
  if (best.cost + off > kLocalTrustBam || best.cost >= t2 || t2 < kLocalMinTheta2Bam) return false;
  *out = best;
  return true;
}

}  // namespace fast
}  // namespace kin
}  // namespace redarm
