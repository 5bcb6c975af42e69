// Float comparisons on a float's bits, for the hot paths (a G0's newline to its jog, the IK's
// answer, the S_JOG's range test): a float compare is a libm call of ~60-80 cycles on the
// AVR, these are a few integer instructions. Shared by every module (no dependencies).
#pragma once

#include <stdint.h>
#include <string.h>

namespace redarm {

inline uint32_t float_bits(float f) {
  uint32_t b;
  memcpy(&b, &f, sizeof(b));
  return b;
}

// False for inf and NaN (exponent all ones), from the high half of the float's bits: a 16-bit
// test on the AVR where the 32-bit mask and compare take twice the instructions.
inline bool finite_high(uint32_t b) { return ((uint16_t)(b >> 16) & 0x7F80u) != 0x7F80u; }

// A key whose signed order is the float order (-0 and +0 equal). NaN sorts above +inf (or,
// with its sign bit, below -inf), so `lo <= v && v <= hi` fails for it as the float test does.
inline int32_t float_order(float f) {
  const uint32_t b = float_bits(f);
  return (b & 0x80000000u) ? -(int32_t)(b & 0x7FFFFFFFu) : (int32_t)b;
}

// The float of an order key (float_order's inverse; -0 comes back as +0).
inline float float_of_order(int32_t k) {
  const uint32_t b = k < 0 ? (0x80000000u | (uint32_t)-k) : (uint32_t)k;
  float f;
  memcpy(&f, &b, sizeof(f));
  return f;
}
constexpr int32_t kOrderInf = 0x7F800000;  // float_order(+inf); -kOrderInf is -inf's

// Two non-negative floats (fabsf results): their bits are in their order. NaN (bits above
// +inf's) is never the larger, as with `a > b` on floats.
constexpr uint32_t kInfBits = 0x7F800000u;
inline bool nonneg_greater(uint32_t a_bits, uint32_t b_bits) {
  return a_bits > b_bits && a_bits <= kInfBits;
}

}  // namespace redarm
