// The fixed-point selector's building blocks: the arm prepared once, one precise evaluation
// of both elbows at a psi, and the psi arcs a |P2|^2 bound leaves.
// Speed over size here: on the AVR -Os turns every constant shift into a loop.
#pragma GCC optimize("O3")
#include <string.h>

#include "common/float_bits.h"
#include "kinematics/ik_fast.h"
#include "kinematics/kin_internal.h"

namespace redarm {
namespace kin {
namespace fast {

using fx::atan2_bam;
using fx::bam_of_rad;
using fx::sqrt_u32;

namespace {

constexpr float kQ6 = 64.0f, kQ12 = 4096.0f;

int32_t r2_at(const ArmModel& arm, float theta2_rad) {
  const float l1 = arm.link_mm[0], l2 = arm.link_mm[1];
  return (int32_t)((l1 * l1 + l2 * l2 + 2.0f * l1 * l2 * cos(theta2_rad)) * kQ12 + 0.5f);
}

void prepare(const ArmModel& arm, FxArm* a) {
  memset(a, 0, sizeof(*a));
  const float l1 = arm.link_mm[0], l2 = arm.link_mm[1], l3 = arm.link_mm[2];
  // P2 is within l1 + l2 of the base and l3 of the wrist: 1/64 mm must hold it in 16 bits,
  // and the precise solve's products (l_q4 * 2 l1 l2 / 256) in 31.
  if (!detail::arm_valid(arm) || (l1 + l2 + 2.0f * l3) * kQ6 > 32000.0f ||
      (l1 + l2) * 16.0f * (2.0f * l1 * l2 * kQ12 / 256.0f) > 2.0e9f)
    return;
  a->l3 = (int16_t)(l3 * kQ6 + 0.5f);
  a->l1l2_sq = (int32_t)((l1 * l1 + l2 * l2) * kQ12 + 0.5f);
  a->two_l1l2 = (int32_t)(2.0f * l1 * l2 * kQ12 + 0.5f);
  a->l1_q4 = (int16_t)(l1 * 16.0f + 0.5f);
  a->l2_q4 = (int16_t)(l2 * 16.0f + 0.5f);
  a->l1 = (int16_t)(l1 * kQ6 + 0.5f);
  a->l2 = (int16_t)(l2 * kQ6 + 0.5f);
  a->l3_sq = (int32_t)a->l3 * a->l3;
  a->reach_q6 = (int32_t)((l1 + l2 + l3) * kQ6 + 0.5f);
  for (int i = 0; i < kJointCount; ++i) {
    a->lo_key[i] = float_order(arm.min_rad[i]);
    a->hi_key[i] = float_order(arm.max_rad[i]);
  }
  const float pi = detail::kPi, margin = kLimitMarginBam * fx::kRadPerBam;
  for (int i = 0; i < kJointCount; ++i) {
    const float lo = arm.min_rad[i], hi = arm.max_rad[i];
    if (hi - lo >= 2.0f * pi - 1e-4f) {
      a->free_mask |= (uint8_t)(1u << i);
      a->lo[i] = a->lo_coarse[i] = -32768;
      a->hi[i] = a->hi_coarse[i] = 32767;
      continue;
    }
    if (lo < -pi || hi > pi) return;  // binary angles compare within one turn only
    a->lo[i] = (int16_t)bam_of_rad(lo + margin);
    a->hi[i] = (int16_t)bam_of_rad(hi - margin);
    a->lo_coarse[i] = (int16_t)(a->lo[i] + kCoarseMarginBam);
    a->hi_coarse[i] = (int16_t)(a->hi[i] - kCoarseMarginBam);
  }
  // Elbow R: theta2 in [max(0, min2), max2]; L: |theta2| in [max(0, -max2), -min2]. |P2|^2
  // falls as |theta2| grows, so the largest |theta2| gives the lower bound.
  const float min2 = arm.min_rad[1] + margin, max2 = arm.max_rad[1] - margin;
  const bool free2 = a->free_mask & 2;
  a->r2_lo[0] = r2_at(arm, free2 || max2 > pi ? pi : max2);
  a->r2_hi[0] = r2_at(arm, free2 || min2 < 0.0f ? 0.0f : min2);
  if (!free2 && max2 < 0.0f) a->r2_lo[0] = a->r2_hi[0] + 1;  // no elbow R at all
  a->r2_lo[1] = r2_at(arm, free2 || -min2 > pi ? pi : -min2);
  a->r2_hi[1] = r2_at(arm, free2 || max2 > 0.0f ? 0.0f : -max2);
  if (!free2 && min2 >= 0.0f) a->r2_lo[1] = a->r2_hi[1] + 1;
  a->table = fx::two_link_table_matches(l1, l2);
  a->usable = true;
}

}  // namespace

namespace {

// x (not 0) shifted left by pairs of bits into [2^30, 2^32), the pairs added to *pairs: as
// sqrt_product's loop, by whole bytes first (one pair a turn of 32-bit shifts there).
inline uint32_t norm_pairs(uint32_t x, uint8_t* pairs) {
  if (x < 0x10000u) {
    x <<= 16;
    *pairs = (uint8_t)(*pairs + 8);
  }
  if (x < 0x1000000u) {
    x <<= 8;
    *pairs = (uint8_t)(*pairs + 4);
  }
  const uint8_t tb = (uint8_t)(x >> 24);
  if (tb < 0x40u) {
    if (tb >= 0x10u) {
      x <<= 2;
      *pairs = (uint8_t)(*pairs + 1);
    } else if (tb >= 0x04u) {
      x <<= 4;
      *pairs = (uint8_t)(*pairs + 2);
    } else {
      x <<= 6;
      *pairs = (uint8_t)(*pairs + 3);
    }
  }
  return x;
}

// fx::sqrt_product(x, y) for x, y below 2^31 (the same bits): both normalized without loops,
// the shift back by whole bytes.
inline uint32_t sqrt_of_product(uint32_t x, uint32_t y) {
  if (x == 0 || y == 0) return 0;
  uint8_t pairs = 0;  // at most 30
  x = norm_pairs(x, &pairs);
  y = norm_pairs(y, &pairs);
  uint32_t p = fx::mul_u16_u16((uint16_t)sqrt_u32(x), (uint16_t)sqrt_u32(y));
  if (pairs >= 16) {
    p >>= 16;
    pairs = (uint8_t)(pairs - 16);
  }
  if (pairs >= 8) {
    p >>= 8;
    pairs = (uint8_t)(pairs - 8);
  }
  return p >> pairs;
}

// a * x for |x| < 2^23 and |a x| < 2^31, by two 16-bit multiplies (x's high 16 bits, its low
// byte) in place of libgcc's 32-bit one.
inline int32_t mul_s16_s24(int16_t a, int32_t x) {
  const int32_t hi = fx::mul_s16_s16(a, (int16_t)(x >> 8));
  return (int32_t)((uint32_t)hi << 8) + fx::mul_s16_u16(a, (uint8_t)x);
}

}  // namespace

void precise_two_link(const FxArm& a, int32_t r2, Bam* t2_abs, Bam* beta) {
  const int32_t d = a.two_l1l2;  // below 2^27 (prepare's bounds)
  int32_t n = r2 - a.l1l2_sq;
  if (n > d) n = d;
  if (n < -d) n = -d;
  const int32_t s = (int32_t)sqrt_of_product((uint32_t)(d - n), (uint32_t)(d + n));  // d sin theta2
  *t2_abs = atan2_bam(s, n);
  const int32_t k1 = mul_s16_s24(a.l1_q4, d >> 8) + mul_s16_s24(a.l2_q4, n >> 8);  // d (l1 + l2 c2)
  const int32_t k2 = mul_s16_s24(a.l2_q4, s >> 8);                                 // d l2 s2
  *beta = atan2_bam(k2, k1);
}

const FxArm& prepared_arm(const ArmModel& arm) {
  static ArmModel cached;
  static FxArm fx_arm;
  static bool have = false;
  static const ArmModel* cached_const = nullptr;  // default_arm() when it is the one cached
  // default_arm() is a const object, never changed: once prepared, its address is enough
  // (the kernel's every call; the compare of its 52 bytes was 335 cycles on the AVR).
  if (have && &arm == cached_const) return fx_arm;
  if (!have || !same_words(&cached, &arm, sizeof(arm) / 4)) {
    cached = arm;
    prepare(arm, &fx_arm);
    have = true;
  }
  cached_const = &arm == &default_arm() ? &arm : nullptr;
  return fx_arm;
}

Bam held_psi(const FxArm& a, const Target& t) {
  Bam held = t.psi_cur;
  if (t.has_phi) {  // theta4 = phi - psi within its limits (a free theta4 passes both tests)
    const int16_t t4 = (int16_t)(Bam)(t.phi - held);
    if (t4 > a.hi[3]) held = (Bam)(t.phi - (Bam)a.hi[3]);
    if (t4 < a.lo[3]) held = (Bam)(t.phi - (Bam)a.lo[3]);
  }
  return held;
}

namespace {

// Elbow E's joints, limits, type and cost into *c, in Sum24s (its sums: at most five 16-bit
// terms, or that doubled plus the cost, below 2^22; inlined per elbow: E constant).
// Its cost is written here, kNoCost when violated; q[3], psi, px, py are already in *c.
template <uint8_t E>
inline __attribute__((always_inline)) bool fill_elbow(const FxArm& a, const Target& t, Bam psi,
                                                      Bam ang, Bam t2, Bam beta, uint16_t viol3,
                                                      uint16_t cost3, Cand* c) {
  const Bam q0 = E == 0 ? (Bam)(ang - beta) : (Bam)(ang + beta);
  const Bam q1 = E == 0 ? t2 : (Bam)(0u - t2);
  const Bam q2 = (Bam)(psi - q0 - q1);
  c->q[0] = q0;
  c->q[1] = q1;
  c->q[2] = q2;
  Sum24 viol = (Sum24)viol3 + outside((int16_t)q0, a.lo[0], a.hi[0]) +
             outside((int16_t)q1, a.lo[1], a.hi[1]) + outside((int16_t)q2, a.lo[2], a.hi[2]);
  const bool neg3 = (int16_t)q2 < 0;
  c->type = (uint8_t)((E ? 2 : 0) | (neg3 ? 1 : 0));
  const uint8_t bit = E ? (neg3 ? 8 : 4) : (neg3 ? 2 : 1);
  if (!(t.allowed & bit)) viol += neg3 ? (uint16_t)(0u - q2) : (uint16_t)(q2 + 1u);
  const Sum24 cost = (Sum24)bam_distance(q0, t.cur[0]) + bam_distance(q1, t.cur[1]) +
                   bam_distance(q2, t.cur[2]) + cost3;
  c->violation = viol;
  if (viol) {
    c->cost = kNoCost;
    c->miss_score = cost + 2 * viol;  // what a feasible point nearby might cost
    return false;
  }
  c->cost = cost;
  return true;
}

inline void unreached(Cand* c) {
  c->cost = c->violation = kNoCost;
  c->type = 0;  // read only where reached; set for the compiler's sake
}

}  // namespace

uint8_t evaluate(const FxArm& a, const Target& t, Bam psi, uint8_t elbow_mask, Cand out[2]) {
  int16_t px, py;
  int32_t r2;
  const uint8_t m = reaching_elbows(a, t, psi, elbow_mask, &px, &py, &r2);
  if (!(m & 1)) unreached(&out[0]);
  if (!(m & 2)) unreached(&out[1]);
  if (!m) return 0;
  // What both elbows share goes into the Cands now: fewer values kept across the calls.
  const Bam q3 = t.has_phi ? (Bam)(t.phi - psi) : t.cur[3];
  for (uint8_t e = 0; e < 2; ++e) {
    if (!((m >> e) & 1)) continue;
    out[e].q[3] = q3;
    out[e].psi = psi;
    out[e].px = px;
    out[e].py = py;
  }
  Bam t2, beta;
  if (!a.table || !fx::two_link_table(r2, &t2, &beta)) precise_two_link(a, r2, &t2, &beta);
  const Bam ang = atan2_bam(py, px);
  uint16_t viol3 = 0;  // theta4 depends on psi only: the same for both elbows
  if (t.has_phi) viol3 = outside((int16_t)q3, a.lo[3], a.hi[3]);
  const uint16_t cost3 = bam_distance(q3, t.cur[3]);
  uint8_t found = 0;
  if ((m & 1) && fill_elbow<0>(a, t, psi, ang, t2, beta, viol3, cost3, &out[0])) ++found;
  if ((m & 2) && fill_elbow<1>(a, t, psi, ang, t2, beta, viol3, cost3, &out[1])) ++found;
  return found;
}

bool evaluate_elbow(const FxArm& a, const Target& t, Bam psi, uint8_t e, Cand* c) {
  int16_t px, py;
  p2_at(a, t, psi, &px, &py);
  const int32_t r2 = fx::mul_s16_s16(px, px) + fx::mul_s16_s16(py, py);
  if (r2 < a.r2_lo[e] || r2 > a.r2_hi[e]) {
    unreached(c);
    return false;
  }
  const Bam q3 = t.has_phi ? (Bam)(t.phi - psi) : t.cur[3];
  c->q[3] = q3;
  c->psi = psi;
  c->px = px;
  c->py = py;
  Bam t2, beta;
  if (!a.table || !fx::two_link_table(r2, &t2, &beta)) precise_two_link(a, r2, &t2, &beta);
  const Bam ang = atan2_bam(py, px);
  const uint16_t viol3 = t.has_phi ? outside((int16_t)q3, a.lo[3], a.hi[3]) : 0;
  const uint16_t cost3 = bam_distance(q3, t.cur[3]);
  return e ? fill_elbow<1>(a, t, psi, ang, t2, beta, viol3, cost3, c)
           : fill_elbow<0>(a, t, psi, ang, t2, beta, viol3, cost3, c);
}

Bam acos_ratio(int32_t num, int32_t den) {
  if (num >= den) return 0;
  if (num <= -den) return fx::kBamHalf;
  return fx::acos_coarse(fx::ratio_q15(num, den));
}

uint8_t reach_arcs(const FxArm& a, const Target& t, int32_t r2_lo, int32_t r2_hi, Arc out[2]) {
  if (r2_lo > r2_hi) return 0;
  if (t.w_q6 == 0) {  // |P2| = l3 whatever psi
    if (a.l3_sq < r2_lo || a.l3_sq > r2_hi) return 0;
    out[0].from = 0;
    out[0].len = kWholeCircle;
    return 1;
  }
  // |P2|^2 = |W|^2 + l3^2 - 2 l3 |W| cos(psi - psi_W): bounds on it are bounds on |delta|.
  // |W| < 2^15: prepare_target bounds it by the reach.
  const int32_t den = 2 * fx::mul_s16_s16(a.l3, (int16_t)t.w_q6), base = t.w2_q12 + a.l3_sq;
  const Bam d_lo = acos_ratio(base - r2_lo, den), d_hi = acos_ratio(base - r2_hi, den);
  if (d_lo >= d_hi) return 0;
  if (d_lo == 0 && d_hi == fx::kBamHalf) {
    out[0].from = 0;
    out[0].len = kWholeCircle;
    return 1;
  }
  if (d_lo == 0) {
    out[0].from = (Bam)(t.psi_w - d_hi);
    out[0].len = (uint16_t)(2u * d_hi);
    return 1;
  }
  if (d_hi == fx::kBamHalf) {
    out[0].from = (Bam)(t.psi_w + d_lo);
    out[0].len = (uint16_t)(2u * (fx::kBamHalf - d_lo));
    return 1;
  }
  out[0].from = (Bam)(t.psi_w - d_hi);
  out[1].from = (Bam)(t.psi_w + d_lo);
  out[0].len = out[1].len = (uint16_t)(d_hi - d_lo);
  return 2;
}

uint8_t psi_at_r2(const FxArm& a, const Target& t, int32_t r2, Bam out[2]) {
  if (t.w_q6 == 0) return 0;
  const int32_t den = 2 * fx::mul_s16_s16(a.l3, (int16_t)t.w_q6), num = t.w2_q12 + a.l3_sq - r2;
  if (num > den || num < -den) return 0;
  // acos_ratio's range tests, less what the line above decided
  const Bam d = num == den ? 0 : num == -den ? fx::kBamHalf : fx::acos_coarse(fx::ratio_q15(num, den));
  out[0] = (Bam)(t.psi_w - d);
  out[1] = (Bam)(t.psi_w + d);
  return d == 0 ? 1 : 2;
}

uint8_t intersect(const Arc& x, const Arc& y, Arc out[2]) {
  if (x.len == 0 || y.len == 0) return 0;
  if (x.len == kWholeCircle) {
    out[0] = y;
    return 1;
  }
  if (y.len == kWholeCircle) {
    out[0] = x;
    return 1;
  }
  uint8_t n = 0;
  const uint16_t d = (uint16_t)(y.from - x.from);  // y starts this far into x
  if (d < x.len) {
    out[n].from = y.from;
    out[n].len = y.len < x.len - d ? y.len : (uint16_t)(x.len - d);
    ++n;
  }
  const uint16_t d2 = (uint16_t)(x.from - y.from);  // x starts this far into y
  if (d2 != 0 && d2 < y.len) {
    out[n].from = x.from;
    out[n].len = x.len < y.len - d2 ? x.len : (uint16_t)(y.len - d2);
    ++n;
  }
  return n;
}

uint8_t sample_pieces(const FxArm& a, const Target& t, uint8_t elbows, uint16_t bound, Arc* out,
                      uint8_t* out_elbows, uint8_t cap) {
  Arc window = {0, kWholeCircle};
  if (t.has_phi && !(a.free_mask & 8)) {
    window.from = (Bam)(t.phi - (Bam)a.hi[3]);
    window.len = (uint16_t)(a.hi[3] - a.lo[3]);
  }
  Arc near = {0, kWholeCircle};
  if (bound < fx::kBamHalf) {
    near.from = (Bam)(t.psi_cur - bound);
    near.len = (uint16_t)(2u * bound);
  }
  const bool same = a.r2_lo[0] == a.r2_lo[1] && a.r2_hi[0] == a.r2_hi[1];
  uint8_t n = 0;
  for (uint8_t e = 0; e < 2; ++e) {
    if (!((elbows >> e) & 1) || (same && e == 1 && (elbows & 1))) continue;
    const uint8_t mask = same ? elbows : (uint8_t)(1u << e);
    Arc reach[2], w[2], fin[2];
    const uint8_t nr = reach_arcs(a, t, a.r2_lo[e], a.r2_hi[e], reach);
    for (uint8_t i = 0; i < nr; ++i) {
      const uint8_t nw = intersect(reach[i], window, w);
      for (uint8_t j = 0; j < nw; ++j) {
        const uint8_t nf = intersect(w[j], near, fin);
        for (uint8_t k = 0; k < nf && n < cap; ++k) {
          out[n] = fin[k];
          out_elbows[n++] = mask;
        }
      }
    }
  }
  return n;
}

}  // namespace fast
}  // namespace kin
}  // namespace redarm
