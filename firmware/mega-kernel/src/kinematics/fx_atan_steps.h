// The atan2 steps in AVR asm, and their C twins, for fx_ratio.cpp (include it from there only:
// it names the tables of fx_tables.h, which each file including them would copy to flash).
#pragma once

#include <stdint.h>

#include "kinematics/fx_lookup.h"
#include "kinematics/fx_math.h"
#include "kinematics/fx_mul.h"
#include "kinematics/fx_tables.h"

namespace redarm {
namespace kin {
namespace fx {
namespace atan_steps {

// The octant's flips, in one byte (three bools cost registers).
enum : uint8_t { kSwap = 1, kXNeg = 2, kYNeg = 4 };

// atan(ay * r / 2^31) in 1/4 binary angle from the table: the ratio ay / ax with r the
// reciprocal of ax in Q31. On the AVR in asm: the product's low byte is never needed, its
// bits 15..30 are three bytes shifted once, and the table's steps are below 256.
inline uint16_t atan_quarter_of(uint16_t ay, uint16_t r) {
#if defined(__AVR__)
  uint16_t q, t;
  uint8_t t1;
  __asm__(
      "mul  %A[ay], %A[r]\n\t"
      "mov  %[t1], r1\n\t"
      "mul  %B[ay], %B[r]\n\t"
      "movw %A[t], r0\n\t"
      "mul  %B[ay], %A[r]\n\t"
      "add  %[t1], r0\n\t"
      "adc  %A[t], r1\n\t"
      "clr  __zero_reg__\n\t"
      "adc  %B[t], __zero_reg__\n\t"
      "mul  %A[ay], %B[r]\n\t"
      "add  %[t1], r0\n\t"
      "adc  %A[t], r1\n\t"
      "clr  __zero_reg__\n\t"
      "adc  %B[t], __zero_reg__\n\t"
      "lsl  %[t1]\n\t"  // t = bits 15..30 (Q16), C = bit 31
      "rol  %A[t]\n\t"
      "rol  %B[t]\n\t"
      "brcs 1f\n\t"  // the ratio rounds to 1 or beyond: bit 31, or Q16 = 0xFFFF
      "mov  r0, %A[t]\n\t"
      "and  r0, %B[t]\n\t"
      "com  r0\n\t"
      "breq 1f\n\t"
      "mov  r30, %B[t]\n\t"  // Z = tab + Q16 >> 8 words
      "clr  r31\n\t"
      "lsl  r30\n\t"
      "rol  r31\n\t"
      "subi r30, lo8(-(%[tab]))\n\t"
      "sbci r31, hi8(-(%[tab]))\n\t"
      "lpm  %A[q], Z+\n\t"
      "lpm  %B[q], Z+\n\t"
      "lpm  r0, Z\n\t"  // the next entry's low byte: the step, mod 256
      "sub  r0, %A[q]\n\t"
      "mul  r0, %A[t]\n\t"
      "add  %A[q], r1\n\t"
      "clr  __zero_reg__\n\t"
      "adc  %B[q], __zero_reg__\n\t"
      "rjmp 2f\n"
      "1:\n\t"
      "ldi  %A[q], 0\n\t"
      "ldi  %B[q], 0x80\n"
      "2:\n"
      : [q] "=&d"(q), [t] "=&r"(t), [t1] "=&r"(t1)
      : [ay] "r"(ay), [r] "r"(r), [tab] "i"(kAtanQuarterBam)
      : "r30", "r31");
  return q;
#else
  const uint32_t t = mul_u16_u16(ay, r);  // ay / ax in Q31
  if (t >= 0x7FFF8000u) return 32768u;    // ratio 1 (and rounding beyond it)
  const uint16_t q16 = shr15_u32(t);          // Q16
  return lookup::lerp8_small(kAtanQuarterBam, (uint8_t)(q16 >> 8), (uint8_t)q16);
#endif
}
#if defined(__AVR__)
// One bit of the normalization, unrolled (up to 7 with ax's high byte not 0): a loop's turn
// costs two cycles more.
#define FX_ATAN_NORM_STEP \
      "sbrc %B[ax], 7\n\t" \
      "rjmp 6f\n\t" \
      "lsl  %A[ax]\n\t" \
      "rol  %B[ax]\n\t" \
      "lsl  %A[ay]\n\t" \
      "rol  %B[ay]\n\t"
// The asm of atan2 on 16 bits, in three parts: the fold into the first octant and the
// normalization of ax into [2^15, 2^16) (q = 0 for (0, 0), which jumps to the end), the
// reciprocal of ax (the table's entry, or interpolated as recip31 does), and the atan table's
// step with the unfolding (atan_quarter_of, unfold_octant). Operands: ax, ay (in, clobbered),
// q (out, r16..r31), t, fl (r16..r31), t1; r30, r31 clobbered.
#define FX_ATAN_FOLD_NORMALIZE \
      "clr  %[fl]\n\t" \
      "sbrs %B[ax], 7\n\t" \
      "rjmp 1f\n\t" \
      "neg  %B[ax]\n\t" \
      "neg  %A[ax]\n\t" \
      "sbc  %B[ax], __zero_reg__\n\t" \
      "ori  %[fl], %[xneg]\n" \
      "1:\n\t" \
      "sbrs %B[ay], 7\n\t" \
      "rjmp 2f\n\t" \
      "neg  %B[ay]\n\t" \
      "neg  %A[ay]\n\t" \
      "sbc  %B[ay], __zero_reg__\n\t" \
      "ori  %[fl], %[yneg]\n" \
      "2:\n\t" \
      "cp   %A[ax], %A[ay]\n\t"  /* ay > ax: swap */ \
      "cpc  %B[ax], %B[ay]\n\t" \
      "brsh 3f\n\t" \
      "movw r30, %A[ax]\n\t" \
      "movw %A[ax], %A[ay]\n\t" \
      "movw %A[ay], r30\n\t" \
      "ori  %[fl], %[swap]\n" \
      "3:\n\t" \
      "tst  %B[ax]\n\t"  /* ax into [2^15, 2^16), ay along; (0, 0) is 0 */ \
      "brne 5f\n\t" \
      "tst  %A[ax]\n\t" \
      "brne 4f\n\t" \
      "ldi  %A[q], 0\n\t" \
      "ldi  %B[q], 0\n\t" \
      "rjmp 9f\n" \
      "4:\n\t" \
      "mov  %B[ax], %A[ax]\n\t" \
      "clr  %A[ax]\n\t" \
      "mov  %B[ay], %A[ay]\n\t" \
      "clr  %A[ay]\n" \
      "5:\n\t" \
      FX_ATAN_NORM_STEP FX_ATAN_NORM_STEP FX_ATAN_NORM_STEP FX_ATAN_NORM_STEP \
      FX_ATAN_NORM_STEP FX_ATAN_NORM_STEP FX_ATAN_NORM_STEP \
      "6:\n\t"
// Z = kRecip31 + bits 7..14 of ax, in words: its first half leaves ax's low byte << 1 in r30
// (the interpolation's t1), the second finishes the address.
#define FX_ATAN_RECIP_Z_LOW \
      "mov  r30, %A[ax]\n\t" \
      "lsl  r30\n\t"
#define FX_ATAN_RECIP_Z_REST \
      "mov  r30, %B[ax]\n\t" \
      "rol  r30\n\t" \
      "clr  r31\n\t" \
      "lsl  r30\n\t" \
      "rol  r31\n\t" \
      "subi r30, lo8(-(%[recip]))\n\t" \
      "sbci r31, hi8(-(%[recip]))\n\t"
#define FX_ATAN_RECIP_ENTRY \
      FX_ATAN_RECIP_Z_LOW FX_ATAN_RECIP_Z_REST \
      "lpm  %A[ax], Z+\n\t"  /* r, 2^31 / ax within 1/256 */ \
      "lpm  %B[ax], Z\n\t"
#define FX_ATAN_RECIP_INTERPOLATED \
      FX_ATAN_RECIP_Z_LOW \
      "mov  %[t1], r30\n\t"  /* t1 = bits 0..6 of ax, << 1 */ \
      FX_ATAN_RECIP_Z_REST \
      "lpm  %A[ax], Z+\n\t"  /* r = entry - (entry - next) t1 / 256: recip31, 2^31 / ax */ \
      "lpm  %B[ax], Z+\n\t" \
      "lpm  r0, Z\n\t" \
      "neg  r0\n\t" \
      "add  r0, %A[ax]\n\t" \
      "mul  r0, %[t1]\n\t" \
      "sub  %A[ax], r1\n\t" \
      "clr  __zero_reg__\n\t" \
      "sbc  %B[ax], __zero_reg__\n\t"
#define FX_ATAN_TABLE_UNFOLD \
      "mul  %A[ay], %A[ax]\n\t"  /* t1:t = bits 8..31 of ay r (atan_quarter_of) */ \
      "mov  %[t1], r1\n\t" \
      "mul  %B[ay], %B[ax]\n\t" \
      "movw %A[t], r0\n\t" \
      "mul  %B[ay], %A[ax]\n\t" \
      "add  %[t1], r0\n\t" \
      "adc  %A[t], r1\n\t" \
      "clr  __zero_reg__\n\t" \
      "adc  %B[t], __zero_reg__\n\t" \
      "mul  %A[ay], %B[ax]\n\t" \
      "add  %[t1], r0\n\t" \
      "adc  %A[t], r1\n\t" \
      "clr  __zero_reg__\n\t" \
      "adc  %B[t], __zero_reg__\n\t" \
      "lsl  %[t1]\n\t"  /* t = Q16, C = bit 31 */ \
      "rol  %A[t]\n\t" \
      "rol  %B[t]\n\t" \
      "brcs 7f\n\t" \
      "mov  r0, %A[t]\n\t" \
      "and  r0, %B[t]\n\t" \
      "com  r0\n\t" \
      "breq 7f\n\t" \
      "mov  r30, %B[t]\n\t" \
      "clr  r31\n\t" \
      "lsl  r30\n\t" \
      "rol  r31\n\t" \
      "subi r30, lo8(-(%[atan]))\n\t" \
      "sbci r31, hi8(-(%[atan]))\n\t" \
      "lpm  %A[q], Z+\n\t" \
      "lpm  %B[q], Z+\n\t" \
      "lpm  r0, Z\n\t" \
      "sub  r0, %A[q]\n\t" \
      "mul  r0, %A[t]\n\t" \
      "add  %A[q], r1\n\t" \
      "clr  __zero_reg__\n\t" \
      "adc  %B[q], __zero_reg__\n\t" \
      "rjmp 8f\n" \
      "7:\n\t" \
      "ldi  %A[q], 0\n\t"  /* ratio 1: q = 32768 */ \
      "ldi  %B[q], 0x80\n" \
      "8:\n\t" \
      "subi %A[q], 0xFE\n\t"  /* (q + 2) >> 2 */ \
      "sbci %B[q], 0xFF\n\t" \
      "lsr  %B[q]\n\t" \
      "ror  %A[q]\n\t" \
      "lsr  %B[q]\n\t" \
      "ror  %A[q]\n\t" \
      "sbrs %[fl], 0\n\t"  /* kSwap: a quarter - a */ \
      "rjmp 10f\n\t" \
      "neg  %B[q]\n\t" \
      "neg  %A[q]\n\t" \
      "sbc  %B[q], __zero_reg__\n\t" \
      "subi %B[q], 0xC0\n" \
      "10:\n\t" \
      "sbrs %[fl], 1\n\t"  /* kXNeg: a half - a */ \
      "rjmp 11f\n\t" \
      "neg  %B[q]\n\t" \
      "neg  %A[q]\n\t" \
      "sbc  %B[q], __zero_reg__\n\t" \
      "subi %B[q], 0x80\n" \
      "11:\n\t" \
      "sbrs %[fl], 2\n\t"  /* kYNeg: -a */ \
      "rjmp 9f\n\t" \
      "neg  %B[q]\n\t" \
      "neg  %A[q]\n\t" \
      "sbc  %B[q], __zero_reg__\n" \
      "9:\n"
#define FX_ATAN_OPERANDS                                                                       \
  : [ax] "+r"(ax), [ay] "+r"(ay), [q] "=&d"(q), [t] "=&r"(t), [fl] "=&d"(flips), [t1] "=&r"(t1) \
  : [recip] "i"(kRecip31), [atan] "i"(kAtanQuarterBam), [swap] "M"(kSwap), [xneg] "M"(kXNeg),   \
    [yneg] "M"(kYNeg)                                                                            \
  : "r30", "r31"

// atan2_coarse(y, x) for the AVR: the steps of its C (fx_ratio.cpp) in one asm block, as
// sample() calls it 11 times a target: the flips in one register, the normalization by a
// loop of at most 7 (rarely over 3), the reciprocal entry in ax's registers, no saved ones.
inline Bam atan2_coarse_avr(int16_t y, int16_t x) {
  uint16_t ax = (uint16_t)x, ay = (uint16_t)y, q, t;
  uint8_t flips, t1;
  __asm__(FX_ATAN_FOLD_NORMALIZE FX_ATAN_RECIP_ENTRY FX_ATAN_TABLE_UNFOLD FX_ATAN_OPERANDS);
  return q;
}

// atan2_bam(y, x) for x, y in int16_t on the AVR: the same with the reciprocal interpolated.
inline Bam atan2_bam16_avr(int16_t y, int16_t x) {
  uint16_t ax = (uint16_t)x, ay = (uint16_t)y, q, t;
  uint8_t flips, t1;
  __asm__(FX_ATAN_FOLD_NORMALIZE FX_ATAN_RECIP_INTERPOLATED FX_ATAN_TABLE_UNFOLD FX_ATAN_OPERANDS);
  return q;
}
#endif

}  // namespace atan_steps
}  // namespace fx
}  // namespace kin
}  // namespace redarm
