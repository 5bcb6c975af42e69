// Table lookups shared by the fixed-point functions (fx_math.cpp, fx_ratio.cpp): word pairs
// from flash, linear interpolation by the inline multiplies, leading zeros as powers of two.
#pragma once

#include <stdint.h>

#include "board/pgm.h"
#include "kinematics/fx_mul.h"

namespace redarm {
namespace kin {
namespace fx {
namespace lookup {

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

// Entry i of a table in flash and the low byte of entry i + 1: all a step below 256 needs
// ((b - a) mod 256 = b_lo - a_lo), three `lpm` instead of four.
struct PairLo {
  uint16_t a;
  uint8_t b_lo;
};
inline PairLo pgm_pair_lo(const uint16_t* p) {
  PairLo r;
#if defined(__AVR__)
  __asm__(
      "lpm  %A0, Z+\n\t"
      "lpm  %B0, Z+\n\t"
      "lpm  %1, Z\n\t"
      : "=&r"(r.a), "=r"(r.b_lo), "+z"(p));
#else
  r.a = p[0];
  r.b_lo = (uint8_t)p[1];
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
  const PairLo e = pgm_pair_lo(tab + i);
  return (uint16_t)(e.a + mulhi_u8_u8((uint8_t)(e.b_lo - (uint8_t)e.a), frac));
}

// The same for a table that may fall (steps of either sign, below 2^15).
inline uint16_t lerp8_signed(const uint16_t* tab, uint16_t i, uint8_t frac) {
  const Pair e = pgm_pair(tab + i);
  return (uint16_t)(e.a + mulhi_s16_u8((int16_t)(e.b - e.a), frac));
}

// v >> n for the whole bytes of n (n < 32): n keeps the 0..7 bits left to shift. The AVR
// shifts a 32-bit value one bit per loop turn; bytes are moves.
inline uint32_t shr_whole_bytes(uint32_t v, uint8_t* n) {
  if (*n >= 16) {
    v >>= 16;
    *n = (uint8_t)(*n - 16);
  }
  if (*n >= 8) {
    v >>= 8;
    *n = (uint8_t)(*n - 8);
  }
  return v;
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

}  // namespace lookup
}  // namespace fx
}  // namespace kin
}  // namespace redarm
