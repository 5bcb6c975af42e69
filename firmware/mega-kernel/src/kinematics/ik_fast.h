// Internals of the fixed-point selector (solve_nearest_fast): the arm and the target in
// binary angles and 1/64 mm, one evaluation of both elbows at a psi, the feasible psi arcs.
#pragma once

#include <string.h>

#include "kinematics/fx_math.h"
#include "kinematics/fx_mul.h"
#include "kinematics/kinematics.h"

namespace redarm {
namespace kin {
namespace fast {

using fx::Bam;

constexpr uint32_t kNoCost = 0xFFFFFFFFu;
constexpr Bam kLimitMarginBam = 3;  // stay this far inside a limit: float rounding at the edge
// Sampling uses a coarse atan2 (2e-3 rad): its limits are this much narrower, so that every
// sample it accepts is feasible when solved precisely (at most 0.2 deg of range unused; near
// full stretch the coarse two-link solve can be off by more: close_in in ik_fast.cpp).
constexpr int16_t kCoarseMarginBam = 32;
// A type check's piece that misses the limits by at most this much may hide a sliver (the
// limit margins are 3 binary angles, the boundaries' rounding about as much).
constexpr uint32_t kSliverBam = 16;

// The arm in fixed point (prepared once per arm; see prepared_arm).
struct FxArm {
  bool usable;           // lengths fit the 1/64 mm scale
  bool table;            // the two-link table is this arm's
  int16_t l3;            // 1/64 mm
  int32_t l1l2_sq;       // l1^2 + l2^2, Q12
  int32_t two_l1l2;      // 2 l1 l2, Q12
  int16_t l1_q4, l2_q4;  // 1/16 mm
  int16_t l1, l2;        // 1/64 mm
  int32_t l3_sq;         // Q12
  int32_t reach_q6;      // l1 + l2 + l3
  int16_t lo[4], hi[4];  // limits as signed binary angles, margins applied
  int32_t lo_key[4], hi_key[4];  // the float limits' order keys (emit's final check)
  int16_t lo_coarse[4], hi_coarse[4];
  uint8_t free_mask;     // joints whose range is a whole turn
  int32_t r2_lo[2], r2_hi[2];  // per elbow (R, L): |P2|^2 within reach and theta2's limits
};
const FxArm& prepared_arm(const ArmModel& arm);

// One request in fixed point.
struct Target {
  int16_t wx, wy;  // the wrist, 1/64 mm
  Bam cur[4];
  Bam psi_cur;
  int32_t w2_q12;  // |W|^2
  int32_t w_q6;    // |W|
  Bam psi_w;       // direction of W
  bool has_phi;
  Bam phi;
  TypeMask allowed;
  bool t4_clamped;  // the current theta4 was outside its limits (without phi it is kept)
};

// |W|^2, |W| and W's direction, from the wrist (t->wx, t->wy).
inline void set_wrist_polar(Target* t) {
  t->w2_q12 = (int32_t)((uint32_t)fx::sq_s16(t->wx) + (uint32_t)fx::sq_s16(t->wy));
  t->w_q6 = (int32_t)fx::sqrt_u32((uint32_t)t->w2_q12);
  t->psi_w = fx::atan2_coarse(t->wy, t->wx);
}

// A configuration found by the search.
struct Cand {
  Bam q[4];
  Bam psi;
  int16_t px, py;      // the end of link 2 at psi, 1/64 mm (for the rates)
  uint32_t cost;       // sum |dtheta| in binary angle units; kNoCost when none
  uint32_t violation;  // when reachable but not feasible: how far outside the limits and
                       // the allowed theta3 sign (binary angle units), else 0 or kNoCost
  uint32_t miss_score;  // when violated: its cost plus twice the violation
  uint8_t type;
};

// x >> 15 of a product that fits 31 bits, by a shift left and whole bytes (-Os would loop).
inline int16_t shr15(int32_t x) { return (int16_t)((uint32_t)((uint32_t)x << 1) >> 16); }

// The end of link 2 at psi, 1/64 mm: P2 = W - l3 (cos psi, sin psi).
inline void p2_at(const FxArm& a, const Target& t, Bam psi, int16_t* px, int16_t* py) {
  const fx::SinCos u = fx::sincos_q15(psi);
  *px = (int16_t)(t.wx - shr15(fx::mul_s16_s16(a.l3, u.c)));
  *py = (int16_t)(t.wy - shr15(fx::mul_s16_s16(a.l3, u.s)));
}

// The elbows of elbow_mask whose |P2|^2 bounds (a's r2_lo, r2_hi) hold r2.
template <typename A>
inline uint8_t elbows_within(const A& a, int32_t r2, uint8_t elbow_mask) {
  uint8_t m = 0;
  if ((elbow_mask & 1) && r2 >= a.r2_lo[0] && r2 <= a.r2_hi[0]) m |= 1;
  if ((elbow_mask & 2) && r2 >= a.r2_lo[1] && r2 <= a.r2_hi[1]) m |= 2;
  return m;
}

// P2 at psi, |P2|^2 (Q12), and which elbows of elbow_mask reach it: within their |P2|^2 bounds.
inline uint8_t reaching_elbows(const FxArm& a, const Target& t, Bam psi, uint8_t elbow_mask,
                               int16_t* px, int16_t* py, int32_t* r2) {
  p2_at(a, t, psi, px, py);
  *r2 = fx::mul_s16_s16(*px, *px) + fx::mul_s16_s16(*py, *py);
  return elbows_within(a, *r2, elbow_mask);
}

// x / k for k in 1..6 (the search's grid shares), exactly, by multiplying (libgcc's 16-bit
// division is about 200 cycles on the AVR): the magic numbers are exact for every 16-bit x.
// The product's high word, shifted (a 32-bit shift by 17 or 18 was a loop of 120 cycles).
inline uint16_t div_by_small(uint16_t x, uint8_t k) {
  switch (k) {
    case 1: return x;
    case 2: return (uint16_t)(x >> 1);
    case 3: return (uint16_t)(fx::mulhi_u16_u16(x, 0xAAABu) >> 1);
    case 4: return (uint16_t)(x >> 2);
    case 5: return (uint16_t)(fx::mulhi_u16_u16(x, 0xCCCDu) >> 2);
    default: return (uint16_t)(fx::mulhi_u16_u16(x, 0xAAABu) >> 2);
  }
}

// Where a candidate of this cost goes among the cap least kept in c[0..*n), least first: its
// slot, freed by moving the costlier ones up, or cap when it is not among them.
template <typename T>
uint8_t least_slot(T* c, uint8_t* n, uint8_t cap, uint32_t cost) {
  uint8_t i = *n < cap ? (*n)++ : cap;
  if (i == cap) {
    if (cost >= c[cap - 1].cost) return cap;
    i = (uint8_t)(cap - 1);
  }
  for (; i > 0 && c[i - 1].cost > cost; --i) c[i] = c[i - 1];
  return i;
}

// Equal bytes, compared 32 bits at a time: on the AVR half the cycles of memcmp's byte loop,
// on a path taken every solve (the arm and the current pose against their caches).
inline bool same_words(const void* x, const void* y, uint8_t words) {
  const uint8_t* a = (const uint8_t*)x;
  const uint8_t* b = (const uint8_t*)y;
  for (uint8_t i = 0; i < words; ++i, a += 4, b += 4) {
    uint32_t u, v;
    memcpy(&u, a, 4);
    memcpy(&v, b, 4);
    if (u != v) return false;
  }
  return true;
}

// n bytes from src to dst (n a constant): on the AVR unrolled, four cycles a byte (avr-gcc
// makes a memcpy a loop, and field by field it kept pointers in the frame).
template <uint8_t n>
inline void copy_bytes(void* dst, const void* src) {
#if defined(__AVR__)
  __asm__ volatile(
      ".rept %[n]\n\t"
      "ld   __tmp_reg__, Z+\n\t"
      "st   X+, __tmp_reg__\n\t"
      ".endr\n\t"
      : "+x"(dst), "+z"(src)
      : [n] "i"(n)
      : "memory");
#else
  memcpy(dst, src, n);
#endif
}

// How far v lies outside [lo, hi] (0 inside).
inline uint16_t outside(int16_t v, int16_t lo, int16_t hi) {
  if (v < lo) return (uint16_t)(lo - v);
  if (v > hi) return (uint16_t)(v - hi);
  return 0;
}

// |a - b| of two binary angles, the short way round.
inline uint16_t bam_distance(Bam a, Bam b) {
  const int16_t d = (int16_t)(Bam)(a - b);
  return d < 0 ? (uint16_t)(0 - (uint16_t)d) : (uint16_t)d;
}

// The solution type (SolutionType's value) by the signs of theta2 and theta3.
inline uint8_t type_of(Bam theta2, Bam theta3) {
  return (uint8_t)(((int16_t)theta2 < 0 ? 2 : 0) | ((int16_t)theta3 < 0 ? 1 : 0));
}

// As detail::psi_boundaries, in binary angles and fixed point (ik_fast_bounds.cpp): the psi
// where feasibility or the type can change (reach, theta2's limits as |P2|, theta1 and theta3
// at their limits, theta3 at 0 and pi), within about 2e-4 rad. Returns how many (<= cap).
uint8_t psi_boundaries_fx(const FxArm& a, const Target& t, Bam* out, uint8_t cap);

constexpr uint8_t kMaxBoundaries = 36;  // 12 radius + 6 theta1 + 16 theta3, with room
// The boundaries sorted, ties merged, theta4's window's ends added with phi; at least one
// (the whole circle is then one piece). b holds kMaxBoundaries + 2. Returns how many.
uint8_t distinct_boundaries(const FxArm& a, const Target& t, Bam* b);
// The middle of piece i of those m boundaries, from b[i] to the next (the last round through
// the wrap to b[0]); b[i] itself for a piece narrower than 2.
inline Bam piece_middle(const Bam* b, uint8_t m, uint8_t i) {
  const uint16_t len = m == 1 ? 0xFFFFu : (uint16_t)(b[(uint8_t)(i + 1) % m] - b[i]);
  return (Bam)(b[i] + len / 2);
}
// How far |P2|^2 at psi lies outside elbow e's bounds, in units of its rounding (1/64 mm
// positions: about 2 (|px| + |py|) in Q12), at most 255.
uint8_t reach_miss(const FxArm& a, const Target& t, Bam psi, uint8_t e);

// The type check (ik_fast_type.cpp): each psi piece between the closed-form boundaries where
// feasibility can change solved at its middle, for the elbows in elbow_mask and t.allowed.
// Writes the feasible middles, least cost first, at most cap; returns how many (0: none of
// those types is feasible anywhere, or an abort). *least_violation: the least violation of
// the middles that were not (kNoCost: none reached); when it is within a few binary angles
// the piece may be a sliver narrower than they resolve, which only the float selector sees.
uint8_t feasible_midpoints(const FxArm& a, const Target& t,
                           uint8_t elbow_mask, Cand* out, uint8_t cap, uint32_t* least_violation);

// The bounded search (ik_fast.cpp): true with its answer in *out (or a stop request's
// Aborted); false when it found nothing or cannot hold the request, and solve_nearest_fast
// asks the float selector.
bool solve(const ArmModel& arm, const IkRequest& req, const Joints& current, TypeMask prefer,
           IkResult* out);

// The request in fixed point (ik_fast_io.cpp); false (the float selector takes over and says
// why) on bad input or a wrist out of reach.
bool prepare_target(const FxArm& a, const ArmModel& arm, const IkRequest& req,
                    const Joints& current, Target* t);

// The answer in floats (ik_fast_io.cpp), the float limits checked once more: the arm's last
// line of defence. False when they fail.
bool emit(const FxArm& a, const IkRequest& req, const Joints& current, const Target& t,
          const Cand& c, IkResult* out);

// The current psi, brought into the theta4 window when phi is asked for.
Bam held_psi(const FxArm& a, const Target& t);

// A sum below 2^24 (one sample's cost, violation, miss): three bytes on the AVR, where each
// 32-bit add and compare takes a byte more; natively uint32_t, the same values.
#if defined(__AVR__)
typedef __uint24 Sum24;
#else
typedef uint32_t Sum24;
#endif

// |theta2| and beta from |P2|^2 exactly (law of cosines with the sine from the square root).
void precise_two_link(const FxArm& a, int32_t r2, Bam* t2_abs, Bam* beta);

// What the search keeps of a sample, per elbow: its cost (kNoCost where unreachable, out of
// limits or of a type not allowed), violation (0 when feasible, kNoCost when unreachable),
// type and, when violated, miss (cost + 2 violation: what a feasible point nearby might cost).
struct Sample {
  uint32_t cost[2], violation[2], miss[2];
  uint8_t type[2];
};
// The sampling evaluate (ik_fast_sample.cpp): as evaluate with only what the search keeps,
// coarse (the table even at its coarse ends, atan2 within 2e-3 rad) within limits narrowed
// by kCoarseMarginBam, so that what passes here passes evaluate. Only the elbows of
// elbow_mask are written; miss only where the violation is neither 0 nor kNoCost.
void sample(const FxArm& a, const Target& t, Bam psi, uint8_t elbow_mask, Sample* out);

// Both elbows at psi (elbow_mask bit 0: R, bit 1: L); fills out[0..1] (cost kNoCost where
// unreachable, out of limits or of a type not allowed), precisely (the table where it is
// fine, else the two-link solve; atan2 within 1e-4 rad). Returns how many are feasible.
uint8_t evaluate(const FxArm& a, const Target& t, Bam psi, uint8_t elbow_mask, Cand out[2]);
// evaluate's out[e] alone, for elbow e (0 R, 1 L), into *c (which is feasible: the return):
// the callers that solve one elbow keep one Cand, not two (a smaller frame on the AVR).
bool evaluate_elbow(const FxArm& a, const Target& t, Bam psi, uint8_t e, Cand* c);

// The joints' rates along the self-motion at a solved candidate, per 2 kProbeBam (128) of psi,
// from the two-link Jacobian (saturated near full stretch).
void rates_at(const FxArm& a, const Target& t, const Cand& c, int16_t rate[4]);
// Moves a precisely solved candidate along the self-motion to the least of a linear model of
// the joints (its rates at the candidate; ik_fast_polish.cpp); true when that is feasible and
// cheaper (then *best is it).
bool polish(const FxArm& a, const Target& t, Cand* best);
// polish, and when it moved and did not land on a kink (a joint at its current value) or a
// limit, once more from there with the model measured there (reusing the first model saves
// two solves but measurably worsens the result near limits).
void polish_twice(const FxArm& a, const Target& t, Cand* best);
// The local path: the current elbow at the held psi, polished; true only with a proof that
// nothing else is nearer (small moves), else the search runs (and *out is not an answer).
// *held: the precise solve at the held psi (cost kNoCost when not feasible).
bool local(const FxArm& a, const Target& t, Cand* out, Cand* held);

// psi arcs (start, length) where the end of link 2 is within an elbow's |P2|^2 bounds.
struct Arc {
  Bam from;
  uint16_t len;  // 0xFFFF: the whole circle
};
constexpr uint16_t kWholeCircle = 0xFFFF;
// Writes at most 2 arcs; returns their count.
uint8_t reach_arcs(const FxArm& a, const Target& t, int32_t r2_lo, int32_t r2_hi, Arc out[2]);
// Intersection of two arcs: at most 2 pieces; returns their count.
uint8_t intersect(const Arc& x, const Arc& y, Arc out[2]);
// The pieces of psi to sample (ik_fast_eval.cpp): the elbows' reach arcs within the theta4
// window and within `bound` of the current psi (no solution farther away can beat one already
// found), at most cap, each with its elbows (both where their arcs are the same).
uint8_t sample_pieces(const FxArm& a, const Target& t, uint8_t elbows, uint16_t bound, Arc* out,
                      uint8_t* out_elbows, uint8_t cap);
// The psi where |P2|^2 = r2 (0, 1 or 2 of them).
uint8_t psi_at_r2(const FxArm& a, const Target& t, int32_t r2, Bam out[2]);

// acos(num / den) as a binary angle in [0, half], den > 0, within about 2e-3 rad (for
// placing samples).
Bam acos_ratio(int32_t num, int32_t den);

}  // namespace fast
}  // namespace kin
}  // namespace redarm
