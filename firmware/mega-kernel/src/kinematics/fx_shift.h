// Shifts and short divisions by bits for the fixed-point code, where avr-gcc's own are loops
// or move every byte: a table's cell and fraction, the fraction bits of a quotient. On the AVR
// by bytes or asm; natively the plain C++, the same bits for every input.
#pragma once

#include <stdint.h>

namespace redarm {
namespace kin {
namespace fx {

// v >> 18 and v's bits 10..17 (a table's cell and fraction): on the AVR v's top three bytes
// shifted twice; from a 32-bit v avr-gcc shifts all four bytes and moves them about.
struct CellFrac {
  uint16_t cell;
  uint8_t frac;
};
static inline CellFrac cell_frac_shr10(uint32_t v) {
  CellFrac r;
#if defined(__AVR__)
  const __uint24 w = (__uint24)(v >> 8) >> 2;
  r.cell = (uint16_t)(w >> 8);
  r.frac = (uint8_t)w;
#else
  r.cell = (uint16_t)(v >> 18);
  r.frac = (uint8_t)(v >> 10);
#endif
  return r;
}

// (rem << 7) / d for rem < d < 2^15: seven bits of a long division. On the AVR a bit in 8
// cycles (the borrow of each compare is the bit, inverted: complemented at the end); avr-gcc
// made the loop 16, with its moves and two compares. Written out, not .rept: avr-gcc sizes
// an asm by its lines, and branches around one it undersized went out of range.
#define REDARM_FRAC_BIT                 \
  "lsl  %A0\n\t"                        \
  "rol  %B0\n\t"                        \
  "cp   %A0, %A2\n\t"                   \
  "cpc  %B0, %B2\n\t"                   \
  "brcs 1f\n\t"                         \
  "sub  %A0, %A2\n\t"                   \
  "sbc  %B0, %B2\n\t"                   \
  "1:\n\t"                              \
  "rol  %1\n\t"
static inline uint8_t frac7_u16(uint16_t rem, uint16_t d) {
#if defined(__AVR__)
  uint8_t q;
  __asm__("clr  %1\n\t" REDARM_FRAC_BIT REDARM_FRAC_BIT REDARM_FRAC_BIT REDARM_FRAC_BIT
          REDARM_FRAC_BIT REDARM_FRAC_BIT REDARM_FRAC_BIT
          "com  %1\n\t"
          "andi %1, 0x7F\n\t"
          : "+r"(rem), "=&d"(q)
          : "r"(d));
  return q;
#else
  uint8_t q = 0;
  for (uint8_t bit = 0; bit < 7; ++bit) {
    rem = (uint16_t)(rem << 1);
    q = (uint8_t)(q << 1);
    if (rem >= d) {
      rem = (uint16_t)(rem - d);
      q |= 1;
    }
  }
  return q;
#endif
}
#undef REDARM_FRAC_BIT

// -x where s is negative, else x: s's sign bit tested where it is (avr-gcc makes such a sign
// a bool first, and compares bools as 16-bit values).
static inline int16_t neg_if_neg(int16_t x, int16_t s) {
#if defined(__AVR__)
  __asm__(  // no label nor last newline: avr-gcc's inliner sizes an asm by its lines
      "sbrs %B1, 7\n\t"
      "rjmp .+6\n\t"  // over the three words below
      "neg  %B0\n\t"
      "neg  %A0\n\t"
      "sbc  %B0, __zero_reg__"
      : "+r"(x)
      : "r"(s));
  return x;
#else
  return s < 0 ? (int16_t)-x : x;
#endif
}

}  // namespace fx
}  // namespace kin
}  // namespace redarm
