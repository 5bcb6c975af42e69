// The psi boundaries of ik_boundaries.cpp in fixed point, for the fast type check: circle
// cuts in 1/64 mm, angles by the precise atan2 (a few ms of soft float saved per check).
#pragma GCC optimize("O3")
#include "kinematics/ik_fast.h"
#include "kinematics/kin_internal.h"

namespace redarm {
namespace kin {
namespace fast {

namespace {

using fx::atan2_bam;

struct Out {
  Bam* psi;
  uint8_t n, cap;
  void add(Bam v) {
    if (n < cap) psi[n++] = v;
  }
};

inline int32_t mul_q15(int32_t v, int32_t q15) { return (v * q15) >> 15; }  // |v|, |q15| < 2^16

// The points at ra from A and rb from B (1/64 mm, radii as squares too), 0 or 2 of them.
uint8_t circle_cut(int32_t ax, int32_t ay, int32_t ra, int32_t bx, int32_t by, int32_t rb,
                   int32_t px[2], int32_t py[2]) {
  const int32_t dx = bx - ax, dy = by - ay;
  const int32_t d2 = dx * dx + dy * dy;
  const int32_t d = (int32_t)fx::sqrt_u32((uint32_t)d2);
  if (d == 0) return 0;  // concentric: no isolated boundary
  const int32_t along = (ra * ra - rb * rb + d2) / (2 * d);  // from A toward B
  int32_t h2 = ra * ra - along * along;
  // Tangent circles are the rule when theta3 = 0 fixes |J2 - W| to l2 + l3: rounding (a few
  // units of 1/64 mm in along) must not lose that point.
  if (h2 < 0) {
    if (h2 < -8 * (ra + 64)) return 0;
    h2 = 0;
  }
  const int32_t h = (int32_t)fx::sqrt_u32((uint32_t)h2);
  const int32_t ux = (dx << 15) / d, uy = (dy << 15) / d;  // |D| < 2^15: no overflow
  const int32_t mx = ax + mul_q15(along, ux), my = ay + mul_q15(along, uy);
  const int32_t hx = mul_q15(h, uy), hy = mul_q15(h, ux);
  px[0] = mx - hx;
  py[0] = my + hy;
  px[1] = mx + hx;
  py[1] = my - hy;
  return 2;
}

// psi of link 3 when link 2 ends at P2: the direction from P2 to the wrist.
inline Bam psi_of_p2(const Target& t, int32_t p2x, int32_t p2y) {
  return atan2_bam(t.wy - p2y, t.wx - p2x);
}

}  // namespace

uint8_t psi_boundaries_fx(const FxArm& a, const Target& t, Bam* psi, uint8_t cap) {
  Out o = {psi, 0, cap};
  const int32_t l1 = a.l1, l2 = a.l2, l3 = a.l3;
  // Reach and theta2 (both a fixed |P2|): |P2|^2 = |W|^2 + l3^2 - 2 l3 |W| cos(psi - psi_W).
  if (t.w_q6 > 0) {
    const Bam psi_w = atan2_bam(t.wy, t.wx);
    const int32_t den = 2 * l3 * t.w_q6, base = t.w2_q12 + a.l3_sq;
    const int32_t r2[6] = {a.l1l2_sq + a.two_l1l2, a.l1l2_sq - a.two_l1l2, a.r2_lo[0],
                           a.r2_hi[0], a.r2_lo[1], a.r2_hi[1]};
    for (uint8_t i = 0; i < 6; ++i) {
      const int32_t num = base - r2[i];
      if (num > den || num < -den) continue;
      // acos(num / den) with the sine from the square root, as precise as atan2.
      const Bam w = atan2_bam((int32_t)fx::sqrt_product((uint32_t)(den - num), (uint32_t)(den + num)), num);
      o.add((Bam)(psi_w + w));
      o.add((Bam)(psi_w - w));
    }
  }
  // theta1 at a limit (or at pi) fixes joint 2: P2 on the circle l2 about it and l3 about W.
  const Bam t1_at[3] = {(Bam)a.lo[0], (Bam)a.hi[0], fx::kBamHalf};
  for (uint8_t i = (a.free_mask & 1) ? 2 : 0; i < 3; ++i) {
    if (detail::aborted()) return o.n;
    const fx::SinCos u = fx::sincos_q15(t1_at[i]);
    int32_t px[2], py[2];
    const uint8_t n = circle_cut(mul_q15(l1, u.c), mul_q15(l1, u.s), l2, t.wx, t.wy, l3, px, py);
    for (uint8_t k = 0; k < n; ++k) o.add(psi_of_p2(t, px[k], py[k]));
  }
  // theta3 at a limit, at 0 (the type's edge) or at pi fixes |J2 - W| = d: J2 on the circle l1
  // about the base. Link 2 leaves J2 at the angle g from the line to W, cos g = (l2 + l3 c3) / d
  // and sin g = l3 s3 / d (the triangle J2-P2-W); both mirror images go in.
  const Bam t3_at[4] = {(Bam)a.lo[2], (Bam)a.hi[2], 0, fx::kBamHalf};
  for (uint8_t i = (a.free_mask & 4) ? 2 : 0; i < 4; ++i) {
    if (detail::aborted()) return o.n;
    const fx::SinCos c3 = fx::sincos_q15(t3_at[i]);
    const int32_t d2 = l2 * l2 + l3 * l3 + 2 * l2 * mul_q15(l3, c3.c);
    if (d2 <= 0) continue;
    const int32_t d = (int32_t)fx::sqrt_u32((uint32_t)d2);
    if (d == 0) continue;
    int32_t jx[2], jy[2];
    const uint8_t n = circle_cut(0, 0, l1, t.wx, t.wy, d, jx, jy);
    const int32_t cg = ((l2 + mul_q15(l3, c3.c)) << 15) / d, sg = (mul_q15(l3, c3.s) << 15) / d;
    for (uint8_t k = 0; k < n; ++k) {
      const int32_t wx = t.wx - jx[k], wy = t.wy - jy[k];  // about d long
      const int32_t w = (int32_t)fx::sqrt_u32((uint32_t)(wx * wx + wy * wy));
      if (w == 0) continue;
      const int32_t ux = (wx << 15) / w, uy = (wy << 15) / w;
      for (int8_t sign = -1; sign <= 1; sign = (int8_t)(sign + 2)) {
        const int32_t s = sign * sg;
        const int32_t dx = mul_q15(ux, cg) - mul_q15(uy, s), dy = mul_q15(uy, cg) + mul_q15(ux, s);
        o.add(psi_of_p2(t, jx[k] + mul_q15(l2, dx), jy[k] + mul_q15(l2, dy)));
      }
    }
  }
  return o.n;
}

}  // namespace fast
}  // namespace kin
}  // namespace redarm
