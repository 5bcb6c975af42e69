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
// up to 16 per unit of psi, 16 times coarser beyond, saturated to +-kRateMax. What rates_at
// computes; rate_pair does its common case (out of line: only rates_slow calls it).
__attribute__((noinline)) int16_t rate_of(int32_t num, const fx::Divisor& d) {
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

// rate_of(n0, d) and rate_of(n1, d) into *r0, *r1 where both are below 2048 in magnitude (16
// per unit of psi: then at most 4096, never saturated) and d is of 2^12 or more (4 + e from
// 1 to 20), the same bits; false (and *r0, *r1 left) where not, for rate_of to take. The
// shift by 4 + e = 8 k + b (b from 1 to 8) worked out once: k whole bytes, then b bits as a
// multiply by 2^(8 - b), whose high byte also tells a shifted |num| of 2^16 or more. On the
// AVR in assembler, both in one loop: 70 cycles a rate, against 130 for rate_of's 32-bit
// shifts and sign logic compiled. Labels share their instruction's line: avr-gcc's inliner
// sizes an asm by its lines, and the LTO unit's growth limit is reached (a few lines more
// and two_link_table or aborted stay calls elsewhere).
inline __attribute__((always_inline)) bool rate_pair(int32_t n0, int32_t n1, const fx::Divisor& d,
                                                     int16_t* r0, int16_t* r1) {
  if (d.zero || d.e < -3) return false;
  // 3 + e = 8 k + b - 1: its bits 0 to 2 are b - 1, bits 3 and 4 are k; bit 7 d's sign
  const uint8_t kb = (uint8_t)((uint8_t)(d.e + 3) | (d.neg ? 0x80 : 0));
#if defined(__AVR__)
  uint32_t w = (uint32_t)n0, n = (uint32_t)n1;
  uint8_t st, m, y0, y1, y2, sg;
  __asm__(
      "ldi  %[m], 0x80\n\t"  // m = 2^(8 - b) = 0x80 >> (b - 1)
      "sbrc %[kb], 2\n\t"
      "swap %[m]\n\t"
      "sbrc %[kb], 1\n\t"
      "lsr  %[m]\n\t"
      "sbrc %[kb], 1\n\t"
      "lsr  %[m]\n\t"
      "sbrc %[kb], 0\n\t"
      "lsr  %[m]\n\t"
      "clr  %[st]\n\t"  // 0 until a rate is too big: also the zero register below
      "set\n\t"         // T: the first of the two
      "1: mov  %[sg], %D[w]\n\t"  // the rate of w (0 for 0), into its top half; bit 7 its sign
      "eor  %[sg], %[kb]\n\t"
      "sbrs %D[w], 7\n\t"
      "rjmp 3f\n\t"
      "com  %A[w]\n\t"  // |num|
      "com  %B[w]\n\t"
      "com  %C[w]\n\t"
      "com  %D[w]\n\t"
      "sec\n\t"
      "adc  %A[w], %[st]\n\t"
      "adc  %B[w], %[st]\n\t"
      "adc  %C[w], %[st]\n\t"
      "adc  %D[w], %[st]\n\t"
      "3: sbrc %[kb], 4\n\t"  // y = |num| >> 8 k in y2 y1 y0 (its top byte 0)
      "rjmp 4f\n\t"
      "sbrc %[kb], 3\n\t"
      "rjmp 5f\n\t"
      "tst  %D[w]\n\t"
      "brne 8f\n\t"
      "mov  %[y2], %C[w]\n\t"
      "mov  %[y1], %B[w]\n\t"
      "mov  %[y0], %A[w]\n\t"
      "rjmp 6f\n\t"
      "4: clr  %[y2]\n\t"
      "mov  %[y1], %D[w]\n\t"
      "mov  %[y0], %C[w]\n\t"
      "rjmp 6f\n\t"
      "5: mov  %[y2], %D[w]\n\t"
      "mov  %[y1], %C[w]\n\t"
      "mov  %[y0], %B[w]\n\t"
      "6: mul  %[y2], %[m]\n\t"  // y >> b = (y m) >> 8: below 2^16 unless y2 m is 256 or more
      "tst  r1\n\t"
      "breq 9f\n\t"
      "8: inc  %[st]\n\t"
      "rjmp 10f\n\t"
      "9: mov  %[y2], r0\n\t"
      "mul  %[y0], %[m]\n\t"
      "mov  %[y0], r1\n\t"
      "mul  %[y1], %[m]\n\t"
      "add  %[y0], r0\n\t"
      "adc  %[y2], r1\n\t"
      "mul  %[y2], %B[rc]\n\t"  // q16 = (y2 y0) recip >> 16
      "movw %C[w], r0\n\t"
      "mul  %[y0], %A[rc]\n\t"
      "mov  %[y1], r1\n\t"
      "mul  %[y2], %A[rc]\n\t"
      "add  %[y1], r0\n\t"
      "adc  %C[w], r1\n\t"
      "adc  %D[w], %[st]\n\t"
      "mul  %[y0], %B[rc]\n\t"
      "add  %[y1], r0\n\t"
      "adc  %C[w], r1\n\t"
      "adc  %D[w], %[st]\n\t"
      "lsr  %D[w]\n\t"  // ((q16 >> 3) + 1) >> 1
      "ror  %C[w]\n\t"
      "lsr  %D[w]\n\t"
      "ror  %C[w]\n\t"
      "lsr  %D[w]\n\t"
      "ror  %C[w]\n\t"
      "sec\n\t"
      "adc  %C[w], %[st]\n\t"
      "adc  %D[w], %[st]\n\t"
      "lsr  %D[w]\n\t"
      "ror  %C[w]\n\t"
      "sbrs %[sg], 7\n\t"
      "rjmp 7f\n\t"
      "neg  %D[w]\n\t"
      "neg  %C[w]\n\t"
      "sbc  %D[w], %[st]\n\t"
      "7: brtc 10f\n\t"  // the first: its rate into n's bottom half, n into w, again
      "clt\n\t"
      "movw %A[w], %A[n]\n\t"
      "movw %A[n], %C[w]\n\t"
      "movw %C[w], %C[n]\n\t"
      "rjmp 1b\n\t"
      "10: clr  __zero_reg__"
      : [w] "+r"(w), [n] "+r"(n), [st] "=&r"(st), [m] "=&d"(m), [y0] "=&r"(y0), [y1] "=&r"(y1),
        [y2] "=&r"(y2), [sg] "=&r"(sg)
      : [rc] "r"(d.recip), [kb] "r"(kb));
  if (st) return false;
  *r0 = (int16_t)(uint16_t)n;
  *r1 = (int16_t)(uint16_t)(w >> 16);
  return true;
#else
  const uint8_t m = (uint8_t)(0x80u >> (kb & 7)), k = (uint8_t)((kb >> 3) & 3);
  int16_t q[2];
  const int32_t num[2] = {n0, n1};
  for (uint8_t i = 0; i < 2; ++i) {  // num 0 gives 0 along the way
    const bool neg = (num[i] < 0) != d.neg;
    const uint32_t x = num[i] < 0 ? 0u - (uint32_t)num[i] : (uint32_t)num[i];
    const uint32_t y = x >> (8 * k);
    if ((y >> 24) != 0 || ((y >> 16) & 0xFF) * m >= 256u) return false;
    const uint16_t x16 = fx::mid16_u24_u8(y, m);
    const uint16_t q16 = fx::mulhi_u16_u16(x16, d.recip);
    const uint16_t a = (uint16_t)((uint16_t)((q16 >> 3) + 1u) >> 1);
    q[i] = neg ? (int16_t)(0 - (int16_t)a) : (int16_t)a;
  }
  *r0 = q[0];
  *r1 = q[1];
  return true;
#endif
}

// rates_at's rates by rate_of alone: a determinant below 2^11 or a rate of 16 or more per
// unit of psi (nearly stretched, rare).
__attribute__((noinline)) void rates_slow(int32_t vp2, int32_t vp1, const fx::Divisor& d,
                                          int16_t rate[4]) {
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
}

}  // namespace

void rates_at(const FxArm& a, const Target& t, const Cand& c, int16_t rate[4]) {
  // theta1' = (v . L2) / (P1 x L2), theta2' = -(v . P2) / (P1 x L2), where v = dP2/dpsi =
  // l3 (sin psi, -cos psi) and L2 = P2 - P1 (Cramer's rule on the two-link Jacobian). The
  // model needs a percent: one reciprocal of the determinant and products, no quotients.
  const fx::SinCos s1 = fx::sincos_q15(c.q[0]);
  const int16_t px = c.px, py = c.py;
  const int16_t vx = (int16_t)(t.wy - py), vy = (int16_t)(px - t.wx);  // W - P2 = l3 e(psi), turned
  const int16_t p1x = fx::mulsh15_s16(a.l1, s1.c), p1y = fx::mulsh15_s16(a.l1, s1.s);
  const int32_t vp2 = fx::mul_s16_s16(vx, px) + fx::mul_s16_s16(vy, py);
  const int32_t vp1 = fx::mul_s16_s16(vx, p1x) + fx::mul_s16_s16(vy, p1y);
  const fx::Divisor d = fx::divisor_of(fx::mul_s16_s16(p1x, py) - fx::mul_s16_s16(p1y, px));  // P1 x L2
  rate[3] = t.has_phi ? (int16_t)(-kPerPsi) : 0;  // theta4 = phi - psi
  int16_t r0, r1;
  if (rate_pair(vp2 - vp1, -vp2, d, &r0, &r1)) {
    // Neither saturated (both at most 4096): theta3's by the difference, which fits.
    rate[0] = r0;
    rate[1] = r1;
    rate[2] = (int16_t)(kPerPsi - r0 - r1);
    return;
  }
  rates_slow(vp2, vp1, d, rate);
}

}  // namespace fast
}  // namespace kin
}  // namespace redarm
