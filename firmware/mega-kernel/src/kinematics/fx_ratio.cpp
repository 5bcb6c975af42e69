// Fixed-point ratios by the reciprocal table (fx_tables.h): atan2 (precise and coarse), num / den
// in Q15 and saturated quotients, with no division. Written for the AVR like fx_math.cpp.
#pragma GCC optimize("O3")
#include "kinematics/fx_math.h"

#include <string.h>

#include "kinematics/fx_atan_steps.h"
#include "kinematics/fx_lookup.h"
#include "kinematics/fx_mul.h"
#include "kinematics/fx_tables.h"

namespace redarm {
namespace kin {
namespace fx {

namespace {

using namespace atan_steps;
using namespace lookup;

// 2^31 / d for d in [2^15, 2^16), from the table: its steps are below 256, the fraction
// has 7 bits (taken as 8 with a zero below).
inline uint16_t recip31(uint16_t d) {
  const uint16_t d2 = (uint16_t)(d << 1);
  const uint16_t* p = kRecip31 + (uint8_t)(d2 >> 8);
  const PairLo r = pgm_pair_lo(p);
  return (uint16_t)(r.a - mulhi_u8_u8((uint8_t)((uint8_t)r.a - r.b_lo), (uint8_t)d2));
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

// atan(ay / ax) for 0 <= ay <= ax, ax in [2^15, 2^16), in 1/4 binary angle.
inline uint16_t atan_ratio(uint16_t ax, uint16_t ay) { return atan_quarter_of(ay, recip31(ax)); }

// v in int16_t: its two high bytes copy bit 15 (by bytes: avr-gcc compares 32 bits after a
// sign extension otherwise).
inline bool fits_s16(int32_t v) {
  uint8_t b[4];
  memcpy(b, &v, sizeof(b));  // little-endian on the AVR and natively
  const uint8_t ext = (b[1] & 0x80) ? 0xFF : 0;
  return b[2] == ext && b[3] == ext;
}

// |x| and |y| folded into the first octant (ax >= ay), and the flips that undo it.
struct Folded16 {
  uint16_t ax, ay;
  uint8_t flips;
};
inline Folded16 fold_octant16(int16_t y, int16_t x) {
  Folded16 f = {(uint16_t)x, (uint16_t)y, 0};
  if (x < 0) {
    f.ax = (uint16_t)(0u - f.ax);
    f.flips = kXNeg;
  }
  if (y < 0) {
    f.ay = (uint16_t)(0u - f.ay);
    f.flips |= kYNeg;
  }
  if (f.ay > f.ax) {
    const uint16_t t = f.ax;
    f.ax = f.ay;
    f.ay = t;
    f.flips |= kSwap;
  }
  return f;
}

// atan2_bam for any 32-bit x, y. Out of line: its 32-bit values would cost the 16-bit path
// (atan2_bam's usual one) a frame of saved registers.
__attribute__((noinline)) Bam atan2_bam_wide(int32_t y, int32_t x) {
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

}  // namespace

Bam atan2_bam(int32_t y, int32_t x) {
  if (!fits_s16(x) || !fits_s16(y)) return atan2_bam_wide(y, x);
#if defined(__AVR__)
  return atan2_bam16_avr((int16_t)y, (int16_t)x);
#else
  // Both in int16_t: the same steps on 16 bits (atan2_bam_wide gives the same for them).
  const Folded16 f = fold_octant16((int16_t)y, (int16_t)x);
  if (f.ax == 0) return 0;  // and ay, below it
  const Pair16 p = normalize_pair16(f.ax, f.ay);
  return unfold_octant(atan_ratio(p.x, p.y), f.flips);
#endif
}

Bam atan2_coarse(int16_t y, int16_t x) {
#if defined(__AVR__)
  return atan_steps::atan2_coarse_avr(y, x);
#else
  const Folded16 f = fold_octant16(y, x);
  if (f.ax == 0) return 0;  // and ay, below it
  const Pair16 p = normalize_pair16(f.ax, f.ay);
  // 2^31 / ax within 1/256: the entry of ax's bits 7..14
  const uint16_t r = ra_pgm_word(kRecip31 + (uint8_t)((uint16_t)(p.x << 1) >> 8));
  return unfold_octant(atan_quarter_of(p.y, r), f.flips);
#endif
}

namespace {

// ratio_q15 by shift loops, for a 16-bit den with a num beyond int16_t (outside the contract
// |num| <= den: its left shifts may overflow, and the fast path would not see where).
__attribute__((noinline)) int16_t ratio_q15_by_loops(int32_t num, int32_t den) {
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

}  // namespace

int16_t ratio_q15(int32_t num, int32_t den) {
  // den into [2^15, 2^16), num along; only n's low 16 bits (two's complement) and sign count.
  uint32_t d = (uint32_t)den;
  int32_t n = num;
  uint16_t d16, n16;
  if (d >= 0x10000u) {
    uint8_t db[4];  // d's bytes (little-endian): its top byte without a 32-bit shift
    memcpy(db, &d, sizeof(db));
    uint8_t top = db[2];
    if (db[3]) {
      d >>= 8;
      n >>= 8;
      top = db[3];
    }
    // >> (8 - z) as * 2^z >> 8: n's bits 8 - z .. 23 - z are in its low 24, sign or not
    const uint8_t m = lead_pow2(top);
    d16 = mid16_u24_u8(d, m);
    n16 = mid16_u24_u8((uint32_t)n, m);
  } else {
    if (!fits_s16(n)) return ratio_q15_by_loops(num, den);
    d16 = (uint16_t)d;
    n16 = (uint16_t)n;
    if (d16 < 0x8000u) {  // << z: n fits 16 bits, so n << z keeps its sign
      if (d16 < 0x100u) {
        d16 = (uint16_t)(d16 << 8);
        n16 = (uint16_t)(n16 << 8);
      }
      const uint8_t m = lead_pow2((uint8_t)(d16 >> 8));
      d16 = mullo_u16_u8(d16, m);
      n16 = mullo_u16_u8(n16, m);
    }
  }
  const bool neg = n < 0;  // shifts keep it
  const uint16_t r = recip31(d16);  // 2^31 / d
  const uint16_t an = neg ? (uint16_t)(0u - n16) : n16;
  uint32_t k = mulhi_u16_u16(an, r);  // |n| / d in Q15
  if (k > 32767u) k = 32767u;
  return neg ? (int16_t)(0 - (int16_t)k) : (int16_t)k;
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

}  // namespace fx
}  // namespace kin
}  // namespace redarm
