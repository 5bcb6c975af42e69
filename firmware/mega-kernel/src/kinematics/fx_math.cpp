// Fixed-point functions by table lookup and linear interpolation (tables in fx_tables.h);
// the ratios (atan2, quotients) are in fx_ratio.cpp.
// Written for the AVR: products of at most 16 x 16 bits by the inline multiplies of fx_mul.h,
// shifts by whole bytes, and variable shifts as multiplies by 2^n (-Os turns shifts of 32-bit
// values into loops).
#pragma GCC optimize("O3")
#include "kinematics/fx_math.h"

#include <string.h>

#include "kinematics/fx_lookup.h"
#include "kinematics/fx_mul.h"
#include "kinematics/fx_shift.h"
#include "kinematics/fx_tables.h"

namespace redarm {
namespace kin {
namespace fx {

namespace {

using namespace lookup;

// sin of x in [0, quarter) (x in 1/65536 turn, given as x4 = 4 x), Q15; the table's steps
// are below 256, so step * frac6 >> 6 is the high byte of step * (frac6 << 2).
inline int16_t quarter_sin4(uint16_t x4) {
  return (int16_t)lerp8_small(kSinQ15, (uint8_t)(x4 >> 8), (uint8_t)x4);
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
      mag = shr_whole_bytes(mag, &right);
      mag >>= right;
    }
  }
  if (mag >= (uint32_t)limit) return false;
  *out = (b3 & 0x80) ? -(int32_t)mag : (int32_t)mag;  // |v| 2^f = 1.m 2^e
  return true;
}

namespace {

// Twice the angle truncated, then halved with rounding (half away from 0): one soft-float
// multiply, no add or conversion. Out of line: inlined, its call costs bam_of_rad's fast path
// a stack frame.
__attribute__((noinline)) Bam bam_of_rad_by_float(float rad) {
  int32_t twice;
  if (!fixed_of_float(rad * kBamPerRad, 1, 0x7FFFFFFF, &twice)) return 0;  // not |rad| < 2e5
  const uint32_t mag = ((uint32_t)(twice < 0 ? -twice : twice) + 1u) >> 1;
  return (Bam)(twice < 0 ? 0u - mag : mag);
}

// kBamPerRad as a float: 0xA2F983 * 2^(140 - 150).
constexpr uint32_t kBamPerRadMant = 0xA2F983u;

}  // namespace

// kRadPerBam as a float: 0xC90FDB * 2^-37.
constexpr uint32_t kRadPerBamMant = 0xC90FDBu;

float rad_of_bam(Bam a) {
  // |a| K = v 2^s K with v in [2^15, 2^16): P = v M (M = K's mantissa) lies in [2^38, 2^40).
  // Its nearest 24 bits need no tie rule: P's lowest set bit is v's (M is odd), so a tie
  // would need v = 2^15, where P is exact in 24 bits.
  if (a == 0) return 0.0f;
#if defined(__AVR__)
  // Why asm: from the C++ below avr-gcc makes a branch tree and then a shift loop for v, nine
  // `mul`s of which three are by v's zero low byte, and a 32-bit compare for the rounding's
  // carry: about 160 cycles a call, this about 75. P's bytes 1..4 are p1 and f's A..C (byte
  // 0 is one partial product's low byte: no carry out of it), the exponent f's D; the float
  // is then packed in place.
  uint32_t f;
  uint16_t v = a;
  uint8_t p1, k, z;
#define RA_NORM_STEP "sbrc %B[v], 7\n\trjmp 3f\n\tlsl %A[v]\n\trol %B[v]\n\tdec %D[f]\n\t"
  __asm__(
      "clr  %[z]\n\t"
      "ldi  %D[f], 129\n\t"  // the biased exponent for P >= 2^39 and s = 0
      "bst  %B[v], 7\n\t"    // the sign, for the end
      "sbrs %B[v], 7\n\t"
      "rjmp 1f\n\t"
      "neg  %B[v]\n\t"
      "neg  %A[v]\n\t"
      "sbc  %B[v], %[z]\n"
      "1:\n\t"
      "tst  %B[v]\n\t"
      "brne 2f\n\t"
      "mov  %B[v], %A[v]\n\t"
      "clr  %A[v]\n\t"
      "subi %D[f], 8\n"
      "2:\n\t"  // up to 7 bits more (v is not 0: a == 0 returned above), unrolled
      RA_NORM_STEP RA_NORM_STEP RA_NORM_STEP RA_NORM_STEP RA_NORM_STEP RA_NORM_STEP RA_NORM_STEP
      "3:\n\t"
      "ldi  %[k], %[m0]\n\t"
      "mul  %A[v], %[k]\n\t"  // bytes 0, 1
      "mov  %[p1], r1\n\t"
      "mul  %B[v], %[k]\n\t"  // bytes 1, 2
      "add  %[p1], r0\n\t"
      "mov  %A[f], r1\n\t"
      "adc  %A[f], %[z]\n\t"
      "ldi  %[k], %[m2]\n\t"
      "mul  %B[v], %[k]\n\t"  // bytes 3, 4
      "mov  %B[f], r0\n\t"
      "mov  %C[f], r1\n\t"
      "mul  %A[v], %[k]\n\t"  // bytes 2, 3
      "add  %A[f], r0\n\t"
      "adc  %B[f], r1\n\t"
      "adc  %C[f], %[z]\n\t"
      "ldi  %[k], %[m1]\n\t"
      "mul  %A[v], %[k]\n\t"  // bytes 1, 2
      "add  %[p1], r0\n\t"
      "adc  %A[f], r1\n\t"
      "adc  %B[f], %[z]\n\t"
      "adc  %C[f], %[z]\n\t"
      "mul  %B[v], %[k]\n\t"  // bytes 2, 3
      "add  %A[f], r0\n\t"
      "adc  %B[f], r1\n\t"
      "adc  %C[f], %[z]\n\t"
      "clr  __zero_reg__\n\t"
      "sbrc %C[f], 7\n\t"  // P < 2^39: one bit up, the exponent one down
      "rjmp 4f\n\t"
      "lsl  %[p1]\n\t"
      "rol  %A[f]\n\t"
      "rol  %B[f]\n\t"
      "rol  %C[f]\n\t"
      "dec  %D[f]\n"
      "4:\n\t"
      "lsl  %[p1]\n\t"  // the rounding bit; a carry out of 24 bits is the next binade,
      "adc  %A[f], %[z]\n\t"  // whose mantissa bits it leaves 0
      "adc  %B[f], %[z]\n\t"
      "adc  %C[f], %[z]\n\t"
      "adc  %D[f], %[z]\n\t"
      "lsl  %C[f]\n\t"  // the leading 1 out, the exponent's low bit in
      "lsr  %D[f]\n\t"
      "ror  %C[f]\n\t"
      "bld  %D[f], 7\n\t"
      : [f] "=&d"(f), [v] "+r"(v), [p1] "=&r"(p1), [k] "=&d"(k), [z] "=&r"(z)
      : [m0] "M"(kRadPerBamMant & 0xFF), [m1] "M"((kRadPerBamMant >> 8) & 0xFF),
        [m2] "M"(kRadPerBamMant >> 16));
#undef RA_NORM_STEP
  float r;
  memcpy(&r, &f, sizeof(r));
  return r;
#else
  const bool neg = (int16_t)a < 0;
  uint16_t v = neg ? (uint16_t)(0u - a) : a;
  uint8_t e = 127 + 2;  // the biased exponent for P >= 2^39 and s = 0
  if (v < 0x100) {
    v = (uint16_t)(v << 8);
    e = (uint8_t)(e - 8);
  }
  const uint8_t z = lead_zeros8((uint8_t)(v >> 8));
  v = (uint16_t)(v << z);
  e = (uint8_t)(e - z);
  uint32_t q = mulhi_u24_k<kRadPerBamMant>((uint32_t)v << 8);  // P >> 8, in [2^30, 2^32)
  if (!(q & 0x80000000u)) {
    q <<= 1;
    --e;
  }
  const uint32_t r = q + 128u;
  uint8_t b[4];  // little-endian; built by bytes (a shift by 23 is a loop of 23 on the AVR)
  if (r < q) {  // rounded up to 2^24: the next power of two
    ++e;
    b[0] = b[1] = 0;
    b[2] = 0;
  } else {
    b[0] = (uint8_t)(r >> 8);
    b[1] = (uint8_t)(r >> 16);
    b[2] = (uint8_t)((uint8_t)(r >> 24) & 0x7F);
  }
  b[2] = (uint8_t)(b[2] | (uint8_t)(e << 7));
  b[3] = (uint8_t)((e >> 1) | (neg ? 0x80 : 0));
  float f;
  memcpy(&f, b, sizeof(f));
  return f;
#endif
}

Bam bam_of_rad(float rad) {
  // The same bits as bam_of_rad_by_float without the soft float: for |rad| in [2^-15, 256)
  // the product's ulp u is at most 1/4, so trunc(2 fl(rad K)) = floor(2 rad K + u) exactly
  // (rounding to nearest moves 2 rad K past an integer k only from within u of it, and k / 2
  // is the even neighbour on a tie); rad K's exact mantissa product P = M K gives it.
  uint8_t b[4];  // little-endian on the AVR and natively; bytes keep 32-bit values out
  memcpy(b, &rad, sizeof(b));
  const uint8_t ex = (uint8_t)((uint8_t)(b[3] << 1) | (uint8_t)(b[2] >> 7));  // biased exponent
  if (ex < 112) return 0;                         // |rad K| < 0.32
  if (ex > 134) return bam_of_rad_by_float(rad);  // |rad| >= 256 (and inf, NaN)
  uint32_t m;  // M, 24 bits with its leading 1
  memcpy(&m, b, sizeof(m));
  const uint32_t p16 = mulhi_u24_k<kBamPerRadMant>(m | 0x800000u);  // P >> 16
  // 2 rad K + u = (P + u') 2^(ex - 159), u' = 2^23 for P >= 2^47, else 2^22: in P16, 128 or 64.
  uint32_t v = p16 + ((p16 & 0x80000000u) ? 128u : 64u);
  uint8_t sh = (uint8_t)(143 - ex);  // 9..31: T = trunc(2 fl(rad K)) = v >> sh
  v = shr_whole_bytes(v, &sh);
  // (T + 1) >> 1 = (v + 2^sh) >> (sh + 1), of which the low 16 bits are the angle: they need
  // v's low 24 only, and the shift is a multiply by 2^(7 - sh).
  v += ra_pgm_byte(kPow2 + sh);
  const uint16_t mag = mid16_u24_u8(v, ra_pgm_byte(kPow2 + 7 - sh));
  return (Bam)((b[3] & 0x80) ? 0u - mag : mag);
}

SinCos sincos_q15(Bam a) {
  const uint16_t x4 = (uint16_t)(a << 2);  // the angle in the quadrant, times 4
#if defined(__AVR__)
  // Why asm: cos as the C's bits from the entries below quarter - x, i = x4 >> 8 and f its low
  // byte: sin(quarter - x) = e[255 - i] + (d (256 - f)) >> 8 (d = e[256 - i] - e[255 - i]) is
  // e[256 - i] - ceil(d f / 256), for f = 0 and x = 0 too (e[256] = 32767): no branch, and
  // the address is (tab + 510) - 2 i. The ceiling's + 1 is the carry of `neg` on d f's low byte.
  int16_t s, c;
  uint16_t o;
  __asm__(
      "mov  r30, %B[x]\n\t"
      "clr  r31\n\t"
      "lsl  r30\n\t"
      "rol  r31\n\t"
      "movw %A[o], r30\n\t"
      "subi r30, lo8(-(%[tab]))\n\t"
      "sbci r31, hi8(-(%[tab]))\n\t"
      "lpm  %A[s], Z+\n\t"
      "lpm  %B[s], Z+\n\t"
      "lpm  r0, Z\n\t"
      "sub  r0, %A[s]\n\t"
      "mul  r0, %A[x]\n\t"
      "add  %A[s], r1\n\t"
      "clr  __zero_reg__\n\t"
      "adc  %B[s], __zero_reg__\n\t"
      "ldi  r30, lo8(%[tab] + 510)\n\t"
      "ldi  r31, hi8(%[tab] + 510)\n\t"
      "sub  r30, %A[o]\n\t"
      "sbc  r31, %B[o]\n\t"
      "lpm  r0, Z+\n\t"  // e[255 - i]'s low byte
      "adiw r30, 1\n\t"
      "lpm  %A[c], Z+\n\t"
      "lpm  %B[c], Z\n\t"
      "neg  r0\n\t"
      "add  r0, %A[c]\n\t"  // d, below 256
      "mul  r0, %A[x]\n\t"
      "neg  r0\n\t"  // C: d f's low byte not 0
      "sbc  %A[c], r1\n\t"
      "clr  __zero_reg__\n\t"  // eor: C stays
      "sbc  %B[c], __zero_reg__\n\t"
      : [s] "=&r"(s), [c] "=&r"(c), [o] "=&r"(o)
      : [x] "r"(x4), [tab] "i"(kSinQ15)
      : "r30", "r31");
#else
  const int16_t s = quarter_sin4(x4);
  // cos is sin of quarter - x: times 4, 2^16 - x4 (the table ends at 256: x = 0 apart)
  const int16_t c = x4 ? quarter_sin4((uint16_t)(0u - x4)) : 32767;
#endif
  return by_quadrant(a, c, s);
}


uint32_t sqrt_u32(uint32_t x) {
  if (x == 0) return 0;
  // x << 2 half_shift into [2^30, 2^32) (the least such shift): whole bytes first, then 0..3
  // pairs of bits as a multiply by 4^k, of which only bits 8..31 are read.
  uint8_t half_shift = 0;
  while (x < 0x01000000u) {
    x <<= 8;
    half_shift += 4;
  }
  const uint8_t tb = (uint8_t)(x >> 24);
  uint8_t m = 1;
  if (tb < 64) {
    if (tb >= 16) {
      m = 4;
      half_shift += 1;
    } else if (tb >= 4) {
      m = 16;
      half_shift += 2;
    } else {
      m = 64;
      half_shift += 3;
    }
  }
  const uint8_t top = (uint8_t)mulhi_u16_u8((uint16_t)(x >> 16), m);  // 64..255
  const uint16_t frac = mid16_u24_u8(x, m);                           // the bits below it
  const uint16_t lo = ra_pgm_word(kSqrtTop + top - 64);
  const uint32_t hi = top == 255 ? 65536u : ra_pgm_word(kSqrtTop + top - 63);  // 2^16 is no uint16
  const uint32_t s = lo + mulhi_u16_u16((uint16_t)(hi - lo), frac);  // step <= 2^8
  if (half_shift == 0) return s;
  // (s + 2^(h - 1)) >> h, rounded, for h <= 15 (x >= 1): by a byte move and a multiply.
  uint8_t h = half_shift;
  const uint32_t half = h <= 8 ? ra_pgm_byte(kPow2 + h - 1) : (uint32_t)ra_pgm_byte(kPow2 + h - 9) << 8;
  uint32_t v = s + half;
  if (h >= 8) {
    v >>= 8;
    h = (uint8_t)(h - 8);
  }
  return h ? mid16_u24_u8(v, ra_pgm_byte(kPow2 + 8 - h)) : v;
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
  // sqrt_u32 is below 2^16 for every x (checked over all of them): a 16 x 16 product.
  const uint32_t p = mul_u16_u16((uint16_t)sqrt_u32(x), (uint16_t)sqrt_u32(y));
  return shift >= 32 ? 0 : p >> shift;
}

bool two_link_table_matches(float l1_mm, float l2_mm) {
  return l1_mm == kTwoLinkL1Mm && l2_mm == kTwoLinkL2Mm;
}

// The cell test alone bounds r2: cells 8 .. kTwoLinkCells - 9 lie within [R2Lo, R2Hi], and an r2
// below R2Lo wraps v to at least 2^31 - R2Lo, far beyond the last cell.
static_assert((int64_t)(kTwoLinkCells - 8) << 18 <= (int64_t)kTwoLinkR2Hi - kTwoLinkR2Lo &&
                  ((1uL << 31) - (uint32_t)kTwoLinkR2Lo) >> 18 >= (uint32_t)kTwoLinkCells,
              "two_link_table's cell test implies its r2 bounds");

bool two_link_table(int32_t r2_q12, Bam* theta2_abs, Bam* beta) {
  const uint32_t v = (uint32_t)r2_q12 - (uint32_t)kTwoLinkR2Lo;
  const CellFrac cf = cell_frac_shr10(v);
  // The first and last 8 cells: the square-root ends, where interpolation is coarse.
  if ((uint16_t)(cf.cell - 8) >= (uint16_t)(kTwoLinkCells - 16)) return false;
  *theta2_abs = lerp8_signed(kTwoLinkTheta2, cf.cell, cf.frac);
  *beta = lerp8_signed(kTwoLinkBeta, cf.cell, cf.frac);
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



Bam acos_coarse(int16_t k_q15) {
  const uint16_t u = (uint16_t)(k_q15 + 32768);  // 0..65535 for k in [-1, 1)
  return lerp8_signed(kAcosQ15, (uint16_t)(u >> 7), (uint8_t)(u << 1));
}

}  // namespace fx
}  // namespace kin
}  // namespace redarm
