// The fixed-point selector's last step: the sampled best, moved along the self-motion to the
// least sum |dtheta| of a linear model of the joints (their rates from the Jacobian): the
// optimum mostly lies where a joint stays put or meets its limit, which sampling only nears.
#pragma GCC optimize("O3")
#include "kinematics/fx_mul.h"
#include "kinematics/fx_shift.h"
#include "kinematics/ik_fast.h"

namespace redarm {
namespace kin {
namespace fast {

namespace {

constexpr int16_t kProbeBam = 64;    // rates are per 2 kProbeBam of psi (once a difference)
constexpr int16_t kTrustBam = 1024;  // how far (about 0.1 rad of psi) the model is trusted
constexpr uint32_t kLocalTrustBam = 2086;     // 0.2 rad: the local path's reach (as solve_nearest's)
constexpr uint16_t kLocalMinTheta2Bam = 2086;  // |theta2| below 0.2 rad: nearly stretched
constexpr uint16_t kLandedBam = 8;  // polish_twice: a first round landing this near a kink ends it

// Where the model meets a value: at x = 2 kProbe gap / rate of psi. Events are ordered by
// cross products (16 x 16 bits, exact), so a walk divides once, for the event it ends at.
struct Event {
  uint16_t gap, rate;  // |gap| in binary angles, |rate| per 2 kProbe
};
// The slopes' sums (at most 8 rates of 15 bits): 24 bits on the AVR, a byte less per add.
#if defined(__AVR__)
typedef __int24 Sum;
#else
typedef int32_t Sum;
#endif

constexpr Event kTrustEvent = {kTrustBam / (2 * kProbeBam), 1};

inline bool before(const Event& a, const Event& b) {
  // Nearer and at least as fast, or no nearer and no faster, decide without products
  // (rates are at least 1).
  if (a.gap < b.gap && a.rate >= b.rate) return true;
  if (a.gap >= b.gap && a.rate <= b.rate) return false;
  return fx::mul_u16_u16(a.gap, b.rate) < fx::mul_u16_u16(b.gap, a.rate);
}

// An event's x (below 2^10, as gap < 8 rate), by long division in 16 bits: the integer
// part by subtraction (at most 8), then 7 bits (the remainder stays below rate < 2^15).
uint16_t x_of(const Event& ev) {
  uint16_t rem = ev.gap;
  uint8_t whole = 0;
  while (rem >= ev.rate) {
    rem = (uint16_t)(rem - ev.rate);
    ++whole;
  }
  return (uint16_t)((uint16_t)whole << 7 | fx::frac7_u16(rem, ev.rate));
}

// The walk's nearest stop so far: the trust until a limit is found (which the reach tests
// already are: no products needed). Apart from the breakpoints' array, so that it stays in
// registers.
struct Stop {
  Event ev;
  bool limited;
};

// An event ahead within the trust is the stop when it is the nearest so far.
inline __attribute__((always_inline)) void offer_stop(Stop& s, Event ev, uint16_t reach) {
  if (ev.gap <= reach && (!s.limited || before(ev, s.ev))) {
    s.ev = ev;
    s.limited = true;
  }
}

// One joint's events along the downhill, where it moves at r (not 0) per 2 kProbe: its limit
// ahead (and, for theta3, the type's edge), then its current value ahead as a breakpoint.
// Unrolled per joint: a loop over arrays costs the AVR pointer arithmetic and a frame. The
// directions by sign bits: avr-gcc makes a comparison of two bools a 16-bit one.
template <bool kTheta3>
inline __attribute__((always_inline)) void joint_events(Stop& s, Event* bp, uint8_t& nb, int16_t r,
                                                        uint16_t q, int16_t di, int16_t lo,
                                                        int16_t hi, bool r3) {
  const bool down = r < 0;
  const uint16_t ar = (uint16_t)fx::neg_if_neg(r, r);
  // Within the trust: gap < 8 ar, i.e. before kTrustEvent.
  const uint16_t reach = ar < 0x2000 ? (uint16_t)((ar << 3) - 1) : 0xFFFFu;
  // Unsigned: the gaps wrap, never overflow.
  offer_stop(s, Event{(uint16_t)(down ? q - (uint16_t)lo : (uint16_t)hi - q), ar}, reach);
  if (kTheta3 && down == r3)  // toward theta3 = 0 from above, or -1 from below
    offer_stop(s, Event{(uint16_t)(r3 ? q : 0xFFFFu - q), ar}, reach);
  // Toward its current value (di of the other sign than r), at least a binary angle of psi
  // away (gap 2 kProbe >= ar; di = 0 fails it): nearer ones are left out (their slope counts
  // as falling; counting them as reached moves less and, in the small-move tests, ends
  // slightly worse).
  if ((int16_t)(di ^ r) < 0) {
    const uint16_t gap = (uint16_t)fx::neg_if_neg(di, di);
    if (gap <= reach && gap > (uint16_t)((uint16_t)(ar - 1u) >> 7)) bp[nb++] = Event{gap, ar};
  }
}

// One joint's share of the model's cost slope toward +x: its rate's sign where it is off its
// current value (moving away costs), |rate| where it is on it.
inline int16_t slope_of(int16_t r, int16_t d) { return fx::neg_if_neg(r, d != 0 ? d : r); }

// The model's step from a solved candidate: where along psi (signed binary angles from it)
// the linear model's sum |dtheta| is least within the trust; 0 when nowhere downhill. Out of
// line so that its frame stays small (the AVR reaches 64 bytes of it directly).
__attribute__((noinline)) int16_t model_step(const FxArm& a, const Target& t, const Cand& best) {
  int16_t rate[4];
  rates_at(a, t, best, rate);  // rate[3] is 0 without phi: theta4 then takes no part
  // Each joint's offset from its current value, taken again where needed (kept in an array
  // it costs more in stores and loads than the subtractions).
  const auto d = [&](uint8_t i) { return (int16_t)(Bam)(best.q[i] - t.cur[i]); };
  // Downhill: toward -x when the cost rises with x. Walk the model's events in that
  // direction: a joint reaching its current value (the fall slows by twice its rate), or a
  // limit or theta3 leaving the type's sign (stop). Only events within the trust count.
  Sum slope = (Sum)slope_of(rate[0], d(0)) + slope_of(rate[1], d(1)) + slope_of(rate[2], d(2));
  if (t.has_phi) slope += slope_of(rate[3], d(3));
  const bool forward = slope < 0;
  const Sum fall = forward ? (Sum)-slope : slope;  // > 0: how fast the cost falls
  // The rates toward the walk: negated when it goes back.
  const int16_t flip = forward ? 0 : -1;
  const auto toward = [&](uint8_t i) { return fx::neg_if_neg(rate[i], flip); };
  const bool r3 = !(best.type & 1);  // theta3 >= 0 wanted
  Stop s = {kTrustEvent, false};
  Event bp[4];
  uint8_t nb = 0;
  if (rate[0] != 0)
    joint_events<false>(s, bp, nb, toward(0), best.q[0], d(0), a.lo[0], a.hi[0], r3);
  if (rate[1] != 0)
    joint_events<false>(s, bp, nb, toward(1), best.q[1], d(1), a.lo[1], a.hi[1], r3);
  if (rate[2] != 0)
    joint_events<true>(s, bp, nb, toward(2), best.q[2], d(2), a.lo[2], a.hi[2], r3);
  if (t.has_phi)
    joint_events<false>(s, bp, nb, toward(3), best.q[3], d(3), a.lo[3], a.hi[3], r3);
  // Where the walk ends: the stop, unless the breakpoints slow the fall to nothing before it
  // (then at one of them); the trust itself needs no division.
  Event at = s.ev;
  bool divide = s.limited;
  if (nb == 1) {  // most walks: the breakpoint ends it when it alone stops the fall first
    if (2 * (Sum)bp[0].rate >= fall && (!s.limited || before(bp[0], s.ev))) {
      at = bp[0];
      divide = true;
    }
  } else if (nb != 0) {
    // How much the breakpoints before the stop slow the fall. Those at or past it need not be
    // dropped: in the sorted walk they all come after the ones before it.
    Sum slows = 0;
    for (uint8_t k = 0; k < nb; ++k)
      if (!s.limited || before(bp[k], s.ev)) slows += 2 * (Sum)bp[k].rate;
    if (slows >= fall) {
      divide = true;
      for (uint8_t k = 1; k < nb; ++k) {
        const Event ev = bp[k];
        uint8_t j = k;
        for (; j > 0 && before(ev, bp[j - 1]); --j) bp[j] = bp[j - 1];
        bp[j] = ev;
      }
      Sum down = fall;
      for (uint8_t k = 0; k < nb; ++k) {
        down -= 2 * (Sum)bp[k].rate;
        if (down <= 0) {
          at = bp[k];
          break;
        }
      }
    }
  }
  const int16_t x = divide ? (int16_t)x_of(at) : kTrustBam;
  // The model's gain is at most fall x / (2 kProbe): below a binary angle, a precise solve
  // there (over 1,000 cycles) is not worth it.
  if (fall < 2 * kProbeBam && fx::mul_u16_u16((uint16_t)fall, (uint16_t)x) < 2u * kProbeBam) return 0;
  return forward ? x : (int16_t)-x;
}

}  // namespace

bool polish(const FxArm& a, const Target& t, Cand* best) {
  const uint8_t e = (best->type & 2) ? 1 : 0;
  const int16_t step = model_step(a, t, *best);
  const bool forward = step > 0;
  int16_t x = forward ? step : (int16_t)-step;
  // The model is linear and a limit is a hard edge: when its step lands just outside, back
  // off a little (the joints curve); near the edge of reach, where they curve hard, by half.
  for (uint8_t attempt = 0; attempt < 3 && x > 1; ++attempt) {
    Cand r;
    if (evaluate_elbow(a, t, (Bam)(best->psi + (forward ? x : -x)), e, &r) &&
        r.type == best->type) {
      if (r.cost >= best->cost) return false;
      copy_bytes<sizeof(Cand)>(best, &r);
      return true;
    }
    x = attempt == 0 ? (int16_t)(x - 2 - (x >> 4)) : (int16_t)(x >> 1);
  }
  return false;
}

void polish_twice(const FxArm& a, const Target& t, Cand* best) {
  if (!polish(a, t, best)) return;
  // Landed on a kink of the sum (a joint at its current value) or at a limit, within
  // kLandedBam: the model's event was where it said, and a second round rarely moves.
  // FastSelect p90 excess 0.0048 -> 0.0054 rad without phi, 0.0018 -> 0.0020 with, small
  // moves' median 0.00018 -> 0.00025, for about 900 cycles a far target and 3,000 a 1 mm
  // step (median); at 32 binary angles 0.0060 / 0.0033 for 1,500 a far target.
  const uint8_t joints = t.has_phi ? 4 : 3;
  for (uint8_t i = 0; i < joints; ++i) {
    const Bam q = best->q[i];
    if (bam_distance(q, t.cur[i]) <= kLandedBam || bam_distance(q, (Bam)a.lo[i]) <= kLandedBam ||
        bam_distance(q, (Bam)a.hi[i]) <= kLandedBam)
      return;
  }
  polish(a, t, best);
}

bool local(const FxArm& a, const Target& t, Cand* out, Cand* held_out) {
  // The current elbow at the held psi.
  const uint8_t e = (int16_t)t.cur[1] < 0 ? 1 : 0;
  const Bam held = held_psi(a, t);
  Cand& c = *held_out;
  evaluate_elbow(a, t, held, e, &c);
  // Proof of nearness, as solve_nearest's local path has it: every solution costs at least
  // |dpsi| (the angles sum to psi), so only psi within `cost` of the current one compete,
  // where the linear model is trusted; one of the other elbow moves theta2 across 0, by at
  // least |theta2| (and the model is poor near theta2 = 0 anyway). What the polish cannot
  // change is tested before it (it costs 6,000 cycles): a nearly stretched start, a held psi
  // off the current one, and far moves, which cannot end within the proof's reach.
  const uint16_t t2 = bam_distance(t.cur[1], 0), off = bam_distance(held, t.psi_cur);
  if (c.cost == kNoCost || c.cost > 3 * kLocalTrustBam || t2 < kLocalMinTheta2Bam ||
      off > kLocalTrustBam)
    return false;
  // Polished in *out itself (one Cand fewer in the frame): the caller drops it on false.
  copy_bytes<sizeof(Cand)>(out, &c);
  polish_twice(a, t, out);
  return out->cost + off <= kLocalTrustBam && out->cost < t2;
}

}  // namespace fast
}  // namespace kin
}  // namespace redarm
