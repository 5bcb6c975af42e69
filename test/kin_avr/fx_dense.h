// Dense input sets for the fixed-point primitives and the inline multiplies of fx_mul.h,
// hashed: the AVR's asm paths must give the native C++ path's bits (test-fx-avr compares).
#pragma once

#include <stdint.h>

#include "kinematics/fx_math.h"
#include "kinematics/fx_mul.h"

namespace fxcases {

using namespace redarm::kin;

inline uint32_t dense_mix(uint32_t h, uint32_t v) { return h * 31u + v; }

// 16-bit values that reach every byte pattern's carries and signs: all high bytes with a few
// low bytes, and the reverse.
inline uint16_t dense_u16(uint16_t i) {
  const uint8_t hi = (uint8_t)i, lo = (uint8_t)(i >> 8);
  return (uint16_t)((uint16_t)hi << 8 | (uint8_t)(lo * 37u + 1u));
}

inline uint32_t dense_hash() {
  uint32_t h = 0, lcg = 11;
  auto next = [&lcg]() {
    lcg = lcg * 1664525u + 1013904223u;
    return lcg;
  };
  // Every binary angle, every Q15 cosine argument.
  for (uint32_t a = 0; a < 65536u; ++a) {
    const fx::SinCos s = fx::sincos_q15((fx::Bam)a), c = fx::sincos_coarse((fx::Bam)a);
    h = dense_mix(dense_mix(h, (uint16_t)s.c), (uint16_t)s.s);
    h = dense_mix(dense_mix(h, (uint16_t)c.c), (uint16_t)c.s);
    h = dense_mix(h, fx::acos_coarse((int16_t)a));
  }
  // The multiplies: 2^14 pairs over the byte patterns, and the extremes.
  for (uint32_t i = 0; i < 16384u; ++i) {
    const uint16_t a = dense_u16((uint16_t)(i * 4u)), b = (uint16_t)next();
    const uint8_t b8 = (uint8_t)(i ^ (i >> 8));
    h = dense_mix(h, fx::mul_u16_u16(a, b));
    h = dense_mix(h, (uint32_t)fx::mul_s16_s16((int16_t)a, (int16_t)b));
    h = dense_mix(h, (uint32_t)fx::mul_s16_u16((int16_t)a, b));
    h = dense_mix(h, fx::mul_u16_u8(a, b8));
    h = dense_mix(h, fx::mulhi_u16_u8(a, b8));
    h = dense_mix(h, (uint16_t)fx::mulhi_s16_u8((int16_t)a, b8));
    h = dense_mix(h, fx::mid16_u24_u8(((uint32_t)a << 8 | b8) & 0xFFFFFFu, b8));
    h = dense_mix(h, fx::mulhi_u8_u8((uint8_t)a, b8));
    h = dense_mix(h, (uint16_t)fx::mul_q15((int16_t)a, (int16_t)b));
  }
  static const int16_t ext[] = {0, 1, -1, 127, 128, -128, 255, 256, 32767, -32767, -32768};
  for (int16_t a : ext)
    for (int16_t b : ext) {
      h = dense_mix(h, fx::mul_u16_u16((uint16_t)a, (uint16_t)b));
      h = dense_mix(h, (uint32_t)fx::mul_s16_s16(a, b));
      h = dense_mix(h, (uint32_t)fx::mul_s16_u16(a, (uint16_t)b));
      h = dense_mix(h, (uint16_t)fx::mul_q15(a, b));
    }
  // atan2 on a grid of both signs and every magnitude's leading bit, then 32-bit magnitudes.
  for (int32_t iy = -96; iy < 96; ++iy)
    for (int32_t ix = -96; ix < 96; ++ix) {
      const int32_t my = dense_u16((uint16_t)(iy * 683)) >> ((iy & 15) ^ 7) & 0x7FFF;
      const int32_t mx = dense_u16((uint16_t)(ix * 349)) >> (ix & 15) & 0x7FFF;
      const int16_t y = (int16_t)(iy < 0 ? -my : my), x = (int16_t)(ix < 0 ? -mx : mx);
      h = dense_mix(h, fx::atan2_coarse(y, x));
      h = dense_mix(h, fx::atan2_bam(y, x));
    }
  for (int i = 0; i < 6000; ++i) {
    const uint32_t ry = next(), rx = next();  // one call a statement: the order is fixed
    const int32_t y = (int32_t)ry >> (ry & 31), x = (int32_t)rx >> ((rx >> 8) & 31);
    h = dense_mix(h, fx::atan2_bam(y, x));
    h = dense_mix(h, fx::sqrt_u32((uint32_t)x));
    h = dense_mix(h, fx::sqrt_product((uint32_t)x, (uint32_t)y));
    const int32_t den = (x < 0 ? -x : x) | 1;
    const int32_t num = (int32_t)(next() % (uint32_t)den) * ((i & 1) ? -1 : 1);
    h = dense_mix(h, (uint16_t)fx::ratio_q15(num, den));
    if (x != 0) h = dense_mix(h, (uint16_t)fx::ratio_q15(y, x));  // beyond |num| <= den too
    const fx::Divisor d = fx::divisor_of(x);
    h = dense_mix(dense_mix(dense_mix(h, d.recip), (uint8_t)d.e), d.neg | d.zero << 1);
    h = dense_mix(h, (uint16_t)fx::quotient_sat(y, d, (uint8_t)(i % 32)));
    const int32_t r2 = (int32_t)(10240000u - 40000u + next() % 245840000u);
    fx::Bam t2 = 0, b = 0;
    h = dense_mix(h, fx::two_link_table(r2, &t2, &b));
    h = dense_mix(dense_mix(h, t2), b);
    fx::two_link_coarse(r2, &t2, &b);
    h = dense_mix(dense_mix(h, t2), b);
  }
  return h;
}

// atan2 on 16 bits (its AVR asm) over every x and every y, each against eight partners: the
// int16_t extremes, its neighbours and halves (ratios near 1 and 1/2, signs, swaps) and a
// pseudo-random one.
inline uint32_t dense_atan_hash() {
  uint32_t h = 0, lcg = 7;
  for (uint32_t i = 0; i < 65536u; ++i) {
    lcg = lcg * 1664525u + 1013904223u;
    const int16_t v = (int16_t)i;
    const int16_t w[8] = {0, 1, -32768, 32767, (int16_t)(v + 1), (int16_t)(0 - v),
                          (int16_t)(v >> 1), (int16_t)(lcg >> 16)};
    for (int k = 0; k < 8; ++k) {
      h = dense_mix(dense_mix(h, fx::atan2_coarse(v, w[k])), fx::atan2_coarse(w[k], v));
      h = dense_mix(dense_mix(h, fx::atan2_bam(v, w[k])), fx::atan2_bam(w[k], v));
    }
  }
  return h;
}

}  // namespace fxcases
