// Fixed-point angles and functions for the fast IK: binary angles, Q15 sine/cosine, atan2,
// square root and the default arm's two-link table, all by table lookup (no soft float).
#pragma once

#include <stdint.h>

namespace redarm {
namespace kin {
namespace fx {

// Binary angle: 65536 per turn, so sums and differences wrap for free. As int16_t it is the
// angle in [-pi, pi); one unit is 9.59e-5 rad.
typedef uint16_t Bam;
constexpr float kRadPerBam = 9.5873799e-5f;
constexpr float kBamPerRad = 10430.3784f;
constexpr Bam kBamQuarter = 0x4000;
constexpr Bam kBamHalf = 0x8000;

// rad to the nearest binary angle, wrapped; |rad| < 2e5. One float multiply and a conversion.
Bam bam_of_rad(float rad);
// v * 2^frac_bits truncated toward 0, by the float's bits (no soft-float multiply or
// conversion); false when not finite or |v * 2^frac_bits| >= limit (limit > 0).
bool fixed_of_float(float v, uint8_t frac_bits, int32_t limit, int32_t* out);
// The binary angle as rad in [-pi, pi): the bits of (float)(int16_t)a * kRadPerBam, built
// from an integer product (no soft-float conversion and multiply, about 300 cycles on the AVR).
float rad_of_bam(Bam a);

// cos and sin in Q15 (32767 is 1.0), within 5e-5.
struct SinCos {
  int16_t c, s;
};
SinCos sincos_q15(Bam a);

// atan2(y, x) as a binary angle, within 1e-4 rad of the true angle (0 for (0, 0)).
Bam atan2_bam(int32_t y, int32_t x);

// The square root, within 4e-5 relative, rounded to an integer.
uint32_t sqrt_u32(uint32_t x);
// sqrt(x * y) with 16 significant bits whatever the sizes of x and y.
uint32_t sqrt_product(uint32_t x, uint32_t y);

// From the default arm's table (fx_tables.h): the elbow angle |theta2| and the offset beta of
// theta1 = angle(P2) -+ beta, for |P2|^2 = r2_q12 (positions in 1/64 mm), within 1e-4 rad.
// False outside the annulus, near its edges (where the angles have a square-root
// singularity and the table is coarse), or when the arm's l1, l2 are not the table's.
bool two_link_table(int32_t r2_q12, Bam* theta2_abs, Bam* beta);
bool two_link_table_matches(float l1_mm, float l2_mm);

// Coarse versions for sampling, a few times cheaper: the nearest table entries, within
// 3.2e-3 rad (sincos, as an angle), 2e-3 rad (atan2), or the nearest cell of the two-link
// table (within its step; r2 clamped into the annulus).
SinCos sincos_coarse(Bam a);
Bam atan2_coarse(int16_t y, int16_t x);
void two_link_coarse(int32_t r2_q12, Bam* theta2_abs, Bam* beta);
// num / den in Q15 for |num| <= den, den > 0, within 1e-4 (a reciprocal, no division).
int16_t ratio_q15(int32_t num, int32_t den);
// A divisor prepared once for several quotients: its reciprocal from the table.
struct Divisor {
  uint16_t recip;  // 2^31 / its mantissa in [2^15, 2^16)
  int8_t e;        // |den| = mantissa * 2^e
  bool neg, zero;
};
Divisor divisor_of(int32_t den);
// num * 2^k / den, within 1e-4 relative, rounded, saturated to +-32767 (den 0 too); k <= 31.
int16_t quotient_sat(int32_t num, const Divisor& den, uint8_t k);
// acos(k) for k in Q15 (-32768 is -1), within 2e-3 rad away from |k| = 1 (sqrt-like there).
Bam acos_coarse(int16_t k_q15);

}  // namespace fx
}  // namespace kin
}  // namespace redarm
