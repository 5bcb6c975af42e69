// Inline 16 x 16, 16 x 8 and 24 x 24 bit multiplies for the fixed-point code: on the AVR by
// `mul`, `muls`, `mulsu` in place of avr-gcc's libgcc calls (__umulhisi3 and the like), the
// same bits as the plain C++ (used natively) for every input.
#pragma once

#include <stdint.h>

namespace redarm {
namespace kin {
namespace fx {

// Why asm: avr-gcc 5.4 calls a libgcc helper for every (int32_t)a * b of 16-bit a, b; the
// call, its register moves and the return cost about three times the four `mul`s. r1 is
// avr-gcc's zero register, which `mul` overwrites: each sequence clears it before its end.

// a * b, unsigned 16 x 16 -> 32 bits.
static inline uint32_t mul_u16_u16(uint16_t a, uint16_t b) {
#if defined(__AVR__)
  uint32_t p;
  __asm__(
      "mul  %A1, %A2\n\t"
      "movw %A0, r0\n\t"
      "mul  %B1, %B2\n\t"
      "movw %C0, r0\n\t"
      "mul  %B1, %A2\n\t"
      "add  %B0, r0\n\t"
      "adc  %C0, r1\n\t"
      "clr  __zero_reg__\n\t"
      "adc  %D0, __zero_reg__\n\t"
      "mul  %A1, %B2\n\t"
      "add  %B0, r0\n\t"
      "adc  %C0, r1\n\t"
      "clr  __zero_reg__\n\t"
      "adc  %D0, __zero_reg__\n\t"
      : "=&r"(p)
      : "r"(a), "r"(b));
  return p;
#else
  return (uint32_t)a * b;
#endif
}

// a * b, signed 16 x 16 -> 32 bits.
static inline int32_t mul_s16_s16(int16_t a, int16_t b) {
#if defined(__AVR__)
  int32_t p;
  uint8_t zero;
  __asm__(
      "clr  %1\n\t"
      "muls %B2, %B3\n\t"
      "movw %C0, r0\n\t"
      "mul  %A2, %A3\n\t"
      "movw %A0, r0\n\t"
      "mulsu %B2, %A3\n\t"  // C = the sign of the partial product: its sign extension
      "sbc  %D0, %1\n\t"
      "add  %B0, r0\n\t"
      "adc  %C0, r1\n\t"
      "adc  %D0, %1\n\t"
      "mulsu %B3, %A2\n\t"
      "sbc  %D0, %1\n\t"
      "add  %B0, r0\n\t"
      "adc  %C0, r1\n\t"
      "adc  %D0, %1\n\t"
      "clr  __zero_reg__\n\t"
      : "=&r"(p), "=&r"(zero)
      : "a"(a), "a"(b));  // muls and mulsu take r16..r23 only
  return p;
#else
  return (int32_t)a * b;
#endif
}

// a * a, signed 16 bits -> 32 (mul_s16_s16(a, a)'s bits): three `mul`s, the cross product
// added twice.
static inline int32_t sq_s16(int16_t a) {
#if defined(__AVR__)
  int32_t p;
  uint8_t ext;
  __asm__(
      "muls %B2, %B2\n\t"
      "movw %C0, r0\n\t"
      "mul  %A2, %A2\n\t"
      "movw %A0, r0\n\t"
      "mulsu %B2, %A2\n\t"  // C = the sign of the cross product: ext its sign extension
      "sbc  %1, %1\n\t"
      "add  %B0, r0\n\t"
      "adc  %C0, r1\n\t"
      "adc  %D0, %1\n\t"
      "add  %B0, r0\n\t"
      "adc  %C0, r1\n\t"
      "adc  %D0, %1\n\t"
      "clr  __zero_reg__\n\t"
      : "=&r"(p), "=&r"(ext)
      : "a"(a));
  return p;
#else
  return (int32_t)a * a;
#endif
}

// (a * b) >> 16, signed 16 x 16 (rounded down, as C's >> of a negative): the low byte's
// product gives only its carry, and the result is one register pair, not four registers.
static inline int16_t mulhi_s16_s16(int16_t a, int16_t b) {
#if defined(__AVR__)
  int16_t q;
  uint8_t t, ext;
  __asm__(
      "mul  %A3, %A4\n\t"  // [t q] = bits 8..31
      "mov  %1, r1\n\t"
      "muls %B3, %B4\n\t"
      "movw %A0, r0\n\t"
      "mulsu %B3, %A4\n\t"  // C = the sign of the cross product: ext its sign extension
      "sbc  %2, %2\n\t"
      "add  %1, r0\n\t"
      "adc  %A0, r1\n\t"
      "adc  %B0, %2\n\t"
      "mulsu %B4, %A3\n\t"
      "sbc  %2, %2\n\t"
      "add  %1, r0\n\t"
      "adc  %A0, r1\n\t"
      "adc  %B0, %2\n\t"
      "clr  __zero_reg__\n\t"
      : "=&r"(q), "=&r"(t), "=&r"(ext)
      : "a"(a), "a"(b));
  return q;
#else
  return (int16_t)(((int32_t)a * b) >> 16);
#endif
}

// a * b, signed 16 x unsigned 16 -> 32 bits (|a * b| < 2^31 always holds).
static inline int32_t mul_s16_u16(int16_t a, uint16_t b) {
#if defined(__AVR__)
  int32_t p;
  uint8_t zero;
  __asm__(
      "clr  %1\n\t"
      "mulsu %B2, %B3\n\t"
      "movw %C0, r0\n\t"
      "mul  %A2, %A3\n\t"
      "movw %A0, r0\n\t"
      "mulsu %B2, %A3\n\t"
      "sbc  %D0, %1\n\t"
      "add  %B0, r0\n\t"
      "adc  %C0, r1\n\t"
      "adc  %D0, %1\n\t"
      "mul  %A2, %B3\n\t"
      "add  %B0, r0\n\t"
      "adc  %C0, r1\n\t"
      "adc  %D0, %1\n\t"
      "clr  __zero_reg__\n\t"
      : "=&r"(p), "=&r"(zero)
      : "a"(a), "a"(b));
  return p;
#else
  return (int32_t)a * (int32_t)b;
#endif
}

// a * b, unsigned 16 x 8 -> 24 bits (in a uint32_t).
static inline uint32_t mul_u16_u8(uint16_t a, uint8_t b) {
#if defined(__AVR__)
  uint32_t p;
  __asm__(
      "mul  %A1, %2\n\t"
      "movw %A0, r0\n\t"
      "mul  %B1, %2\n\t"
      "clr  %D0\n\t"
      "mov  %C0, r1\n\t"
      "add  %B0, r0\n\t"
      "adc  %C0, %D0\n\t"
      "clr  __zero_reg__\n\t"
      : "=&r"(p)
      : "r"(a), "r"(b));
  return p;
#else
  return (uint32_t)a * b;
#endif
}

// (a * b) >> 8 in 16 bits, unsigned 16 x 8 (exact: the product is below 2^24).
static inline uint16_t mulhi_u16_u8(uint16_t a, uint8_t b) {
#if defined(__AVR__)
  uint16_t p;
  __asm__(
      "mul  %B1, %2\n\t"
      "movw %A0, r0\n\t"
      "mul  %A1, %2\n\t"
      "add  %A0, r1\n\t"
      "clr  __zero_reg__\n\t"
      "adc  %B0, __zero_reg__\n\t"
      : "=&r"(p)
      : "r"(a), "r"(b));
  return p;
#else
  return (uint16_t)(((uint32_t)a * b) >> 8);
#endif
}

// (a * b) >> 8 in 16 bits, signed 16 x unsigned 8, rounded down like C's >> of a negative.
static inline int16_t mulhi_s16_u8(int16_t a, uint8_t b) {
#if defined(__AVR__)
  int16_t p;
  __asm__(
      "mulsu %B1, %2\n\t"  // the high byte's product, whole: floor(a * b / 256) is it
      "movw %A0, r0\n\t"   // plus the high byte of the low byte's product
      "mul  %A1, %2\n\t"
      "add  %A0, r1\n\t"
      "clr  __zero_reg__\n\t"
      "adc  %B0, __zero_reg__\n\t"
      : "=&r"(p)
      : "a"(a), "a"(b));
  return p;
#else
  return (int16_t)(((int32_t)a * b) >> 8);
#endif
}

// (v * m) >> 8 in 16 bits for v < 2^24: with m = 2^(8 - k), v >> k without a shift loop.
static inline uint16_t mid16_u24_u8(uint32_t v, uint8_t m) {
#if defined(__AVR__)
  uint16_t p;
  __asm__(
      "mul  %A1, %2\n\t"
      "mov  %A0, r1\n\t"
      "mul  %C1, %2\n\t"
      "mov  %B0, r0\n\t"
      "mul  %B1, %2\n\t"
      "add  %A0, r0\n\t"
      "adc  %B0, r1\n\t"
      "clr  __zero_reg__\n\t"
      : "=&r"(p)
      : "r"(v), "r"(m));
  return p;
#else
  return (uint16_t)(((v & 0xFFFFFFu) * m) >> 8);
#endif
}

// (a * K) >> 16 for a, K < 2^24 (24 x 24 -> the top 32 of 48 bits, exact): 9 `mul`s, K's
// bytes as immediates (one register for them, not three); every carry runs to the top byte,
// as the partial sums may pass 2^32.
template <uint32_t K>
static inline uint32_t mulhi_u24_k(uint32_t a) {
#if defined(__AVR__)
  uint32_t p;
  uint8_t c1, zero, k;
  __asm__(
      "clr  %[z]\n\t"
      "clr  %A[p]\n\t"
      "clr  %B[p]\n\t"
      "clr  %C[p]\n\t"
      "clr  %D[p]\n\t"
      "ldi  %[k], %[k0]\n\t"
      "mul  %A[a], %[k]\n\t"  // bytes 0..1: only its carries into byte 2 count
      "mov  %[c1], r1\n\t"
      "mul  %B[a], %[k]\n\t"
      "add  %[c1], r0\n\t"
      "adc  %A[p], r1\n\t"
      "adc  %B[p], %[z]\n\t"
      "adc  %C[p], %[z]\n\t"
      "adc  %D[p], %[z]\n\t"
      "mul  %C[a], %[k]\n\t"
      "add  %A[p], r0\n\t"
      "adc  %B[p], r1\n\t"
      "adc  %C[p], %[z]\n\t"
      "adc  %D[p], %[z]\n\t"
      "ldi  %[k], %[k1]\n\t"
      "mul  %A[a], %[k]\n\t"
      "add  %[c1], r0\n\t"
      "adc  %A[p], r1\n\t"
      "adc  %B[p], %[z]\n\t"
      "adc  %C[p], %[z]\n\t"
      "adc  %D[p], %[z]\n\t"
      "mul  %B[a], %[k]\n\t"
      "add  %A[p], r0\n\t"
      "adc  %B[p], r1\n\t"
      "adc  %C[p], %[z]\n\t"
      "adc  %D[p], %[z]\n\t"
      "mul  %C[a], %[k]\n\t"
      "add  %B[p], r0\n\t"
      "adc  %C[p], r1\n\t"
      "adc  %D[p], %[z]\n\t"
      "ldi  %[k], %[k2]\n\t"
      "mul  %A[a], %[k]\n\t"
      "add  %A[p], r0\n\t"
      "adc  %B[p], r1\n\t"
      "adc  %C[p], %[z]\n\t"
      "adc  %D[p], %[z]\n\t"
      "mul  %B[a], %[k]\n\t"
      "add  %B[p], r0\n\t"
      "adc  %C[p], r1\n\t"
      "adc  %D[p], %[z]\n\t"
      "mul  %C[a], %[k]\n\t"
      "add  %C[p], r0\n\t"
      "adc  %D[p], r1\n\t"
      "clr  __zero_reg__\n\t"
      : [p] "=&r"(p), [c1] "=&r"(c1), [z] "=&r"(zero), [k] "=&d"(k)
      : [a] "r"((__uint24)a), [k0] "M"(K & 0xFF), [k1] "M"((K >> 8) & 0xFF),
        [k2] "M"((K >> 16) & 0xFF));
  return p;
#else
  return (uint32_t)(((uint64_t)(a & 0xFFFFFFu) * (K & 0xFFFFFFu)) >> 16);
#endif
}

// (a * b) >> 8, unsigned 8 x 8: the high byte of the product (avr-gcc makes it 16 x 16).
static inline uint8_t mulhi_u8_u8(uint8_t a, uint8_t b) {
#if defined(__AVR__)
  uint8_t p;
  __asm__(
      "mul  %1, %2\n\t"
      "mov  %0, r1\n\t"
      "clr  __zero_reg__\n\t"
      : "=r"(p)
      : "r"(a), "r"(b));
  return p;
#else
  return (uint8_t)((uint16_t)((uint16_t)a * b) >> 8);
#endif
}

// a * b in 16 bits (the low word), unsigned 16 x 8: a shift left by n as a * 2^n.
static inline uint16_t mullo_u16_u8(uint16_t a, uint8_t b) {
#if defined(__AVR__)
  uint16_t p;
  __asm__(
      "mul  %A1, %2\n\t"
      "movw %A0, r0\n\t"
      "mul  %B1, %2\n\t"
      "add  %B0, r0\n\t"
      "clr  __zero_reg__\n\t"
      : "=&r"(p)
      : "r"(a), "r"(b));
  return p;
#else
  return (uint16_t)((uint32_t)a * b);
#endif
}

// (a * b) >> 16, unsigned 16 x 16: the high word of the product.
static inline uint16_t mulhi_u16_u16(uint16_t a, uint16_t b) {
  return (uint16_t)(mul_u16_u16(a, b) >> 16);  // a whole-word move, no shift
}

// (a * b) >> 15 in 16 bits, signed: the Q15 product (and (int16_t)(-1.0 * -1.0) wraps, as in C).
static inline int16_t mul_q15(int16_t a, int16_t b) {
  return (int16_t)((uint32_t)mul_s16_s16(a, b) << 1 >> 16);
}

// x >> 15 of a product that fits 31 bits, by a shift left and whole bytes.
static inline uint16_t shr15_u32(uint32_t x) { return (uint16_t)((x << 1) >> 16); }

// (a * b) >> 15 in 16 bits, signed, for a product that fits 31 bits (bits 15 to 30 of
// mul_s16_s16): the rates' Q15 products, without a 32-bit value to shift and keep.
static inline int16_t mulsh15_s16(int16_t a, int16_t b) {
#if defined(__AVR__)
  int16_t q;
  uint8_t p1, zero;
  __asm__(
      "clr  %[z]\n\t"
      "muls %B[a], %B[b]\n\t"  // bytes 2, 3 of the product in q
      "movw %A[q], r0\n\t"
      "mul  %A[a], %A[b]\n\t"  // byte 1 (byte 0 never carries)
      "mov  %[p1], r1\n\t"
      "mulsu %B[a], %A[b]\n\t"  // C = the sign of the partial product: its sign extension
      "sbc  %B[q], %[z]\n\t"
      "add  %[p1], r0\n\t"
      "adc  %A[q], r1\n\t"
      "adc  %B[q], %[z]\n\t"
      "mulsu %B[b], %A[a]\n\t"
      "sbc  %B[q], %[z]\n\t"
      "add  %[p1], r0\n\t"
      "adc  %A[q], r1\n\t"
      "adc  %B[q], %[z]\n\t"
      "lsl  %[p1]\n\t"  // << 1: bits 15 to 30
      "rol  %A[q]\n\t"
      "rol  %B[q]\n\t"
      "clr  __zero_reg__"
      : [q] "=&r"(q), [p1] "=&r"(p1), [z] "=&r"(zero)
      : [a] "a"(a), [b] "a"(b));  // muls and mulsu take r16..r23 only
  return q;
#else
  return (int16_t)((uint32_t)((uint32_t)((int32_t)a * b) << 1) >> 16);
#endif
}
}  // namespace fx
}  // namespace kin
}  // namespace redarm
