// Fixed-point functions by table lookup and linear interpolation (tables in fx_tables.h).
// Written for the AVR: products of at most 16 x 16 bits by the inline multiplies of fx_mul.h,
// shifts by whole bytes, and variable shifts as multiplies by 2^n (-Os turns shifts of 32-bit
// values into loops).
#pragma GCC optimize("O3")
#include "kinematics/fx_math.h"

#include <string.h>

#include "kinematics/fx_mul.h"
#include "kinematics/fx_tables.h"

namespace redarm {
namespace kin {
namespace fx {

namespace {

inline uint16_t shr15(uint32_t x) { return shr15_u32(x); }

// Entries i and i + 1 of a table in flash: one address, four `lpm Z+` on the AVR.
struct Pair {
  uint16_t a, b;
};
inline Pair pgm_pair(const uint16_t* p) {
  Pair r;
#if defined(__AVR__)
  __asm__(
      "lpm  %A0, Z+\n\t"
      "lpm  %B0, Z+\n\t"
      "lpm  %A1, Z+\n\t"
      "lpm  %B1, Z\n\t"
      : "=&r"(r.a), "=r"(r.b), "+z"(p));
#else
  r.a = p[0];
  r.b = p[1];
#endif
  return r;
}

// Entry i of a rising table plus frac/256 of its step (steps below 2^16).
inline uint16_t lerp8_rising(const uint16_t* tab, uint16_t i, uint8_t frac) {
  const Pair e = pgm_pair(tab + i);
  return (uint16_t)(e.a + mulhi_u16_u8((uint16_t)(e.b - e.a), frac));
}

// The same for a table whose steps are below 256 (the atan table): one 8 x 8 multiply.
inline uint16_t lerp8_small(const uint16_t* tab, uint8_t i, uint8_t frac) {
  const Pair e = pgm_pair(tab + i);
  return (uint16_t)(e.a + mulhi_u8_u8((uint8_t)(e.b - e.a), frac));
}

// The same for a table that may fall (steps of either sign, below 2^15).
inline uint16_t lerp8_signed(const uint16_t* tab, uint16_t i, uint8_t frac) {
  const Pair e = pgm_pair(tab + i);
  return (uint16_t)(e.a + mulhi_s16_u8((int16_t)(e.b - e.a), frac));
}

// sin of x in [0, quarter) (x in 1/65536 turn, given as x4 = 4 x), Q15; the table's steps are below 256, so
// step * frac6 >> 6 is the high byte of step * (frac6 << 2).
inline int16_t quarter_sin4(uint16_t x4) {
  return (int16_t)lerp8_small(kSinQ15, (uint8_t)(x4 >> 8), (uint8_t)x4);
}

// 2^31 / d for d in [2^15, 2^16), from the table: its steps are below 256, the fraction
// has 7 bits (taken as 8 with a zero below).
inline uint16_t recip31(uint16_t d) {
  const uint16_t d2 = (uint16_t)(d << 1);
  const uint16_t* p = kRecip31 + (uint8_t)(d2 >> 8);
  const Pair r = pgm_pair(p);
  return (uint16_t)(r.a - mulhi_u8_u8((uint8_t)(r.a - r.b), (uint8_t)d2));
}

// The n leading zero bits of hb (not 0); kPow2[n] = 2^n: shifts become multiplies.
inline uint8_t lead_zeros8(uint8_t hb) {
  if (hb >= 16) {
    if (hb >= 64) return hb >= 128 ? 0 : 1;
    return hb >= 32 ? 2 : 3;
  }
  if (hb >= 4) return hb >= 8 ? 4 : 5;
  return hb >= 2 ? 6 : 7;
}
const uint8_t kPow2[8] RA_PROGMEM = {1, 2, 4, 8, 16, 32, 64, 128};

// 2^n alone, for a pair shifted along (the struct return costs moves).
inline uint8_t lead_pow2(uint8_t hb) {
  if (hb >= 16) {
    if (hb >= 64) return hb >= 128 ? 1 : 2;
    return hb >= 32 ? 4 : 8;
  }
  if (hb >= 4) return hb >= 8 ? 16 : 32;
  return hb >= 2 ? 64 : 128;
}

// h >> s for s < 16: a byte move and a multiply by 2^(8 - s) in place of a loop of s.
inline uint16_t shr16_by(uint16_t h, uint8_t s) {
  if (s & 8) h = (uint16_t)(h >> 8);
  s &= 7;
  return s ? mulhi_u16_u8(h, ra_pgm_byte(kPow2 + 8 - s)) : h;
}

// x (not 0) as m * 2^e with m in [2^15, 2^16); e is added to *e.
inline uint16_t normalize16(uint32_t x, int8_t* e) {
  if (x >= 0x10000u) {
    if (x >= 0x1000000u) {
      x >>= 8;
      *e += 8;
    }
    const uint8_t n = lead_zeros8((uint8_t)(x >> 16));  // x >> (8 - n) is in [2^15, 2^16)
    *e = (int8_t)(*e + 8 - n);
    return mid16_u24_u8(x, ra_pgm_byte(kPow2 + n));
  }
  uint16_t m = (uint16_t)x;
  if (m < 0x100u) {
    m = (uint16_t)(m << 8);
    *e -= 8;
  }
  const uint8_t n = lead_zeros8((uint8_t)(m >> 8));
  *e = (int8_t)(*e - n);
  return mullo_u16_u8(m, ra_pgm_byte(kPow2 + n));
}

// cos and sin of a from those of its angle within the quadrant: a quarter turn swaps them
// (one negated), a half turn negates both.
inline SinCos by_quadrant(Bam a, int16_t c, int16_t s) {
  SinCos r;
  if (a & 0x4000) {
    r.c = (int16_t)-s;
    r.s = c;
  } else {
    r.c = c;
    r.s = s;
  }
  if (a & 0x8000) {
    r.c = (int16_t)-r.c;
    r.s = (int16_t)-r.s;
  }
  return r;
}

// The octant's flips, in one byte (three bools cost registers).
enum : uint8_t { kSwap = 1, kXNeg = 2, kYNeg = 4 };

// The full angle from atan of the reduced ratio (1/4 binary angle) and the octant's flips.
inline Bam unfold_octant(uint16_t quarter_bam, uint8_t flips) {
  Bam a = (Bam)((quarter_bam + 2u) >> 2);
  if (flips & kSwap) a = (Bam)(kBamQuarter - a);
  if (flips & kXNeg) a = (Bam)(kBamHalf - a);
  if (flips & kYNeg) a = (Bam)(0u - a);
  return a;
}

// ax (not 0) shifted left into [2^15, 2^16), ay >= 0 along (ay <= ax, so it fits).
struct Pair16 {
  uint16_t x, y;
};
inline Pair16 normalize_pair16(uint16_t ax, uint16_t ay) {
  if (ax < 0x100u) {
    ax = (uint16_t)(ax << 8);
    ay = (uint16_t)(ay << 8);
  }
  const uint8_t m = lead_pow2((uint8_t)(ax >> 8));
  return Pair16{mullo_u16_u8(ax, m), mullo_u16_u8(ay, m)};
}

}  // namespace

bool fixed_of_float(float v, uint8_t frac_bits, int32_t limit, int32_t* out) {
  uint32_t bits;
  memcpy(&bits, &v, sizeof(bits));
  // The exponent from its two bytes: a shift by 23 is a loop of 23 on the AVR.
  const uint8_t b3 = (uint8_t)(bits >> 24), b2 = (uint8_t)(bits >> 16);
  const int16_t e = (int16_t)(uint8_t)((uint8_t)(b3 << 1) | (uint8_t)(b2 >> 7)) - 127 + frac_bits;
  uint32_t mag = 0;
  if (e > 30) return false;  // too large, or inf or NaN (all-ones exponent)
  if (e >= 0) {
    mag = (bits & 0x7FFFFFu) | 0x800000u;
    if (e >= 23) {
      mag <<= (uint8_t)(e - 23);
    } else {
      uint8_t right = (uint8_t)(23 - e);
      if (right >= 16) {
        mag >>= 16;
        right = (uint8_t)(right - 16);
      }
      if (right >= 8) {
        mag >>= 8;
        right = (uint8_t)(right - 8);
      }
      mag >>= right;
    }
  }
  if (mag >= (uint32_t)limit) return false;
  *out = (b3 & 0x80) ? -(int32_t)mag : (int32_t)mag;  // |v| 2^f = 1.m 2^e
  return true;
}

Bam bam_of_rad(float rad) {
  // Twice the angle truncated, then halved with rounding (half away from 0): one soft-float
  // multiply, no add or conversion.
  int32_t twice;
  if (!fixed_of_float(rad * kBamPerRad, 1, 0x7FFFFFFF, &twice)) return 0;  // not |rad| < 2e5
  const uint32_t mag = ((uint32_t)(twice < 0 ? -twice : twice) + 1u) >> 1;
  return (Bam)(twice < 0 ? 0u - mag : mag);
}

SinCos sincos_q15(Bam a) {
  const uint16_t x4 = (uint16_t)(a << 2);  // the angle in the quadrant, times 4
  const int16_t s = quarter_sin4(x4);
  // cos is sin of quarter - x: times 4, 2^16 - x4 (the table ends at 256: x = 0 apart)
  const int16_t c = x4 ? quarter_sin4((uint16_t)(0u - x4)) : 32767;
  return by_quadrant(a, c, s);
}

namespace {

// atan(ay / ax) for 0 <= ay <= ax, ax in [2^15, 2^16), in 1/4 binary angle.
inline uint16_t atan_ratio(uint16_t ax, uint16_t ay) {
  const uint32_t t = mul_u16_u16(ay, recip31(ax));  // ay / ax in Q31
  if (t >= 0x7FFF8000u) return 32768u;  // ratio 1 (and rounding beyond it)
  const uint16_t q16 = shr15(t);        // Q16
  return lerp8_small(kAtanQuarterBam, (uint8_t)(q16 >> 8), (uint8_t)q16);
}

}  // namespace

Bam atan2_bam(int32_t y, int32_t x) {
  uint8_t flips = 0;
  uint32_t ax = (uint32_t)x, ay = (uint32_t)y;
  if (x < 0) {
    ax = 0u - ax;
    flips = kXNeg;
  }
  if (y < 0) {
    ay = 0u - ay;
    flips |= kYNeg;
  }
  if (ay > ax) {
    const uint32_t t = ax;
    ax = ay;
    ay = t;
    flips |= kSwap;
  }
  if (ax == 0) return 0;  // and ay, below it
  // ax into [2^15, 2^16), ay along (only the ratio counts).
  Pair16 p;
  if (ax >= 0x10000u) {
    if (ax >= 0x1000000u) {
      ax >>= 8;
      ay >>= 8;
    }
    const uint8_t m = lead_pow2((uint8_t)(ax >> 16));  // >> (8 - n) as * 2^n >> 8
    p.x = mid16_u24_u8(ax, m);
    p.y = mid16_u24_u8(ay, m);
  } else {
    p = normalize_pair16((uint16_t)ax, (uint16_t)ay);
  }
  return unfold_octant(atan_ratio(p.x, p.y), flips);
}

uint32_t sqrt_u32(uint32_t x) {
  if (x == 0) return 0;
  uint8_t half_shift = 0;  // x was shifted left by 2 * half_shift
  while (x < 0x00400000u) {
    x <<= 8;
    half_shift += 4;
  }
  while (x < 0x40000000u) {
    x <<= 2;
    ++half_shift;
  }
  const uint8_t top = (uint8_t)(x >> 24);  // 64..255
  const uint16_t lo = ra_pgm_word(kSqrtTop + top - 64);
  const uint32_t hi = top == 255 ? 65536u : ra_pgm_word(kSqrtTop + top - 63);  // 2^16 is no uint16
  const uint32_t s = lo + mulhi_u16_u16((uint16_t)(hi - lo), (uint16_t)(x >> 8));  // step <= 2^8
  if (half_shift >= 17) return 0;
  return half_shift ? (s + (1u << (half_shift - 1))) >> half_shift : s;
}

// sqrt(x * y) with 16 significant bits whatever the sizes of x and y.
uint32_t sqrt_product(uint32_t x, uint32_t y) {
  uint8_t shift = 0;
  while (x && x < 0x40000000u) {
    x <<= 2;
    ++shift;
  }
  while (y && y < 0x40000000u) {
    y <<= 2;
    ++shift;
  }
  const uint32_t p = sqrt_u32(x) * sqrt_u32(y);  // each < 2^16
  return shift >= 32 ? 0 : p >> shift;
}

bool two_link_table_matches(float l1_mm, float l2_mm) {
  return l1_mm == kTwoLinkL1Mm && l2_mm == kTwoLinkL2Mm;
}

bool two_link_table(int32_t r2_q12, Bam* theta2_abs, Bam* beta) {
  if (r2_q12 < kTwoLinkR2Lo || r2_q12 > kTwoLinkR2Hi) return false;
  const uint32_t v = (uint32_t)(r2_q12 - kTwoLinkR2Lo);
  const uint16_t cell = (uint16_t)((uint16_t)(v >> 16) >> 2);  // v >> 18, by bytes
  // The first and last 8 cells: the square-root ends, where interpolation is coarse.
  if (cell < 8 || cell >= kTwoLinkCells - 8) return false;
  const uint8_t frac = (uint8_t)((uint16_t)(v >> 8) >> 2);  // bits 10..17
  *theta2_abs = lerp8_signed(kTwoLinkTheta2, cell, frac);
  *beta = lerp8_signed(kTwoLinkBeta, cell, frac);
  return true;
}

void two_link_coarse(int32_t r2_q12, Bam* theta2_abs, Bam* beta) {
  uint32_t v = r2_q12 > kTwoLinkR2Lo ? (uint32_t)(r2_q12 - kTwoLinkR2Lo) : 0;
  v += 1uL << 17;  // the nearest entry
  uint16_t cell = (uint16_t)((uint16_t)(v >> 16) >> 2);
  if (cell > kTwoLinkCells) cell = kTwoLinkCells;
  *theta2_abs = ra_pgm_word(kTwoLinkTheta2 + cell);
  *beta = ra_pgm_word(kTwoLinkBeta + cell);
}

SinCos sincos_coarse(Bam a) {
  const uint16_t x = a & 0x3FFF;
  const uint16_t i = (uint16_t)((x + 32) >> 6);  // the nearest entry, 0..256
  const int16_t s = (int16_t)ra_pgm_word(kSinQ15 + i), c = (int16_t)ra_pgm_word(kSinQ15 + 256 - i);
  return by_quadrant(a, c, s);
}

Bam atan2_coarse(int16_t y, int16_t x) {
  uint8_t flips = 0;
  uint16_t ax = (uint16_t)x, ay = (uint16_t)y;
  if (x < 0) {
    ax = (uint16_t)(0u - ax);
    flips = kXNeg;
  }
  if (y < 0) {
    ay = (uint16_t)(0u - ay);
    flips |= kYNeg;
  }
  if (ay > ax) {
    const uint16_t t = ax;
    ax = ay;
    ay = t;
    flips |= kSwap;
  }
  if (ax == 0) return 0;  // and ay, below it
  const Pair16 p = normalize_pair16(ax, ay);
  const uint16_t r = ra_pgm_word(kRecip31 + (uint8_t)((uint16_t)(p.x << 1) >> 8));  // 2^31 / ax within 1/256
  const uint32_t t = mul_u16_u16(p.y, r);  // ay / ax in Q31
  uint16_t quarter_bam;
  if (t >= 0x7FFF8000u) {
    quarter_bam = 32768u;
  } else {
    const uint16_t q16 = shr15(t);
    quarter_bam = lerp8_small(kAtanQuarterBam, (uint8_t)(q16 >> 8), (uint8_t)q16);
  }
  return unfold_octant(quarter_bam, flips);
}

int16_t ratio_q15(int32_t num, int32_t den) {
  uint32_t d = (uint32_t)den;
  int32_t n = num;
  while (d >= 0x1000000u) {
    d >>= 8;
    n >>= 8;
  }
  while (d >= 0x10000u) {
    d >>= 1;
    n >>= 1;
  }
  while (d < 0x8000u) {
    d <<= 1;
    n <<= 1;
  }
  const uint16_t r = recip31((uint16_t)d);  // 2^31 / d
  const uint16_t an = (uint16_t)(n < 0 ? -n : n);
  uint32_t k = mulhi_u16_u16(an, r);  // |n| / d in Q15
  if (k > 32767u) k = 32767u;
  return n < 0 ? (int16_t)(0 - (int16_t)k) : (int16_t)k;
}

Divisor divisor_of(int32_t den) {
  Divisor d;
  d.neg = den < 0;
  d.zero = den == 0;
  d.e = 0;
  d.recip = d.zero ? 0 : recip31(normalize16(d.neg ? (uint32_t)0 - (uint32_t)den : (uint32_t)den, &d.e));
  return d;
}

int16_t quotient_sat(int32_t num, const Divisor& d, uint8_t k) {
  if (num == 0) return 0;
  const bool neg = (num < 0) != d.neg;
  if (d.zero) return neg ? -32767 : 32767;
  int8_t e = (int8_t)k;  // the quotient is nn / dn * 2^e
  const uint16_t nn = normalize16(num < 0 ? (uint32_t)0 - (uint32_t)num : (uint32_t)num, &e);
  e = (int8_t)(e - d.e);
  const uint32_t q31 = mul_u16_u16(nn, d.recip);  // nn / dn in Q31, below 2^32
  uint32_t q;
  if (e >= 16) q = 32767u;  // nn / dn > 1/2: at least 2^15
  else if (e < -1) q = 0;
  else if (e == 15) q = ((q31 >> 15) + 1u) >> 1;  // rounded
  else q = ((uint32_t)shr16_by((uint16_t)(q31 >> 16), (uint8_t)(14 - e)) + 1u) >> 1;
  if (q > 32767u) q = 32767u;
  return neg ? (int16_t)(0 - (int16_t)q) : (int16_t)q;
}

Bam acos_coarse(int16_t k_q15) {
  const uint16_t u = (uint16_t)(k_q15 + 32768);  // 0..65535 for k in [-1, 1)
  return lerp8_signed(kAcosQ15, (uint16_t)(u >> 7), (uint8_t)(u << 1));
}

}  // namespace fx
}  // namespace kin
}  // namespace redarm
