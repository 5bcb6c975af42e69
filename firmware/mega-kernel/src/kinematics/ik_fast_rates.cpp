// The rates of the joints along the self-motion at a solved candidate, for the polish's
// linear model: the two-link Jacobian by Cramer's rule, one reciprocal and products.
#pragma GCC optimize("O3")
#include "kinematics/fx_mul.h"
#include "kinematics/ik_fast.h"

namespace redarm {
namespace kin {
namespace fast {

namespace {

constexpr int16_t kPerPsi = 128;     // rates are per 128 binary angles of psi (ik_fast.h)
constexpr int16_t kRateMax = 32767;  // rates saturate (near full stretch)

// x >> 4: avr-gcc loops a 32-bit shift by 4 a bit per turn (7 cycles each), unrolled 4.
inline uint32_t shr4_u32(uint32_t x) {
#if defined(__AVR__)
  __asm__(
      "lsr  %D0\n\tror  %C0\n\tror  %B0\n\tror  %A0\n\t"
      "lsr  %D0\n\tror  %C0\n\tror  %B0\n\tror  %A0\n\t"
      "lsr  %D0\n\tror  %C0\n\tror  %B0\n\tror  %A0\n\t"
      "lsr  %D0\n\tror  %C0\n\tror  %B0\n\tror  %A0\n\t"
      : "+r"(x));
  return x;
#else
  return x >> 4;
#endif
}

// |num| 128 / |den| (den as fx::divisor_of's reciprocal), signed, within 1e-3 relative
// up to 16 per unit of psi, 16 times coarser beyond, saturated to +-kRateMax. Inlined: a
// call's pushes and argument moves cost about a third of it (tried: the bits below a byte
// shifted by a multiply, as fx_ratio does, was 30 cycles slower here).
inline __attribute__((always_inline)) int16_t rate_of(int32_t num, const fx::Divisor& d) {
  if (num == 0) return 0;
  const bool neg = (num < 0) != d.neg;
  const int16_t sat = neg ? (int16_t)-kRateMax : kRateMax;
  if (d.zero) return sat;
  uint32_t x = num < 0 ? 0u - (uint32_t)num : (uint32_t)num;
  // |num| 128 / (m 2^e) = |num| recip / 2^(24 + e) = (|num| >> (4 + e)) recip / 2^20: the
  // shift by whole bytes, then by 4, 2 and 1 (a variable shift loops a bit at a time).
  int8_t r = (int8_t)(4 + d.e);
  for (; r < 0; ++r) {  // a determinant below 2^11: stretched, all but saturated
    if (x >= 0x8000u) return sat;
    x <<= 1;
  }
  for (; r >= 8; r = (int8_t)(r - 8)) x >>= 8;
  if (r & 4) x = shr4_u32(x);
  if (r & 2) x >>= 2;
  if (r & 1) x >>= 1;
  uint16_t q;
  if (x < 0x10000u) {
    // Rounded by the bit below: q16 + 8 would wrap in 16 bits at the top, (q16 >> 3) + 1
    // cannot, and is the same as adding bit 3 to q16 >> 4 in fewer instructions.
    const uint16_t q16 = fx::mulhi_u16_u16((uint16_t)x, d.recip);
    q = (uint16_t)((uint16_t)((q16 >> 3) + 1u) >> 1);
  } else {  // above 2048 (16 per unit of psi): 4 bits coarser
    x >>= 4;
    if (x >= 0x10000u) return sat;
    q = (uint16_t)((fx::mul_u16_u16((uint16_t)x, d.recip) + 0x8000u) >> 16);
  }
  if (q > (uint16_t)kRateMax) return sat;
  return neg ? (int16_t)(0 - (int16_t)q) : (int16_t)q;
}

}  // namespace

void rates_at(const FxArm& a, const Target& t, const Cand& c, int16_t rate[4]) {
  // theta1' = (v . L2) / (P1 x L2), theta2' = -(v . P2) / (P1 x L2), where v = dP2/dpsi =
  // l3 (sin psi, -cos psi) and L2 = P2 - P1 (Cramer's rule on the two-link Jacobian). The
  // model needs a percent: one reciprocal of the determinant and products, no quotients.
  const fx::SinCos s1 = fx::sincos_q15(c.q[0]);
  const int16_t px = c.px, py = c.py;
  const int16_t vx = (int16_t)(t.wy - py), vy = (int16_t)(px - t.wx);  // W - P2 = l3 e(psi), turned
  const int16_t p1x = shr15(fx::mul_s16_s16(a.l1, s1.c)), p1y = shr15(fx::mul_s16_s16(a.l1, s1.s));
  const int32_t vp2 = fx::mul_s16_s16(vx, px) + fx::mul_s16_s16(vy, py);
  const int32_t vp1 = fx::mul_s16_s16(vx, p1x) + fx::mul_s16_s16(vy, p1y);
  const fx::Divisor d = fx::divisor_of(fx::mul_s16_s16(p1x, py) - fx::mul_s16_s16(p1y, px));  // P1 x L2
  rate[0] = rate_of(vp2 - vp1, d);
  rate[1] = rate_of(-vp2, d);
  // The three sum to psi, so theta3' = 1 + (v . P1) / (P1 x L2); by the difference, unless
  // a saturated rate (near full stretch) would leave only the saturation.
  int32_t r2;
  if (rate[0] == kRateMax || rate[0] == -kRateMax || rate[1] == kRateMax || rate[1] == -kRateMax)
    r2 = kPerPsi + (int32_t)rate_of(vp1, d);
  else
    r2 = kPerPsi - (int32_t)rate[0] - rate[1];
  rate[2] = (int16_t)(r2 > kRateMax ? kRateMax : r2 < -kRateMax ? -kRateMax : r2);
  rate[3] = t.has_phi ? (int16_t)(-kPerPsi) : 0;  // theta4 = phi - psi
}

}  // namespace fast
}  // namespace kin
}  // namespace redarm
