// Cases whose answers must be the same bit for bit on the ATmega2560 and natively: the
// fixed-point functions and solve_nearest_fast's integer path (16-bit int on the AVR is
// what the native tests cannot see). Inputs are made with integer arithmetic only.
#pragma once

#include <stdint.h>
#include <string.h>

#include "kinematics/fx_math.h"
#include "kinematics/kinematics.h"
#include "fx_dense.h"
#include "fx_eval.h"
#include "fx_polish.h"
#include "fx_samples.h"
#include "fx_setup.h"

namespace fxcases {

using namespace redarm::kin;

struct Hashes {
  uint32_t trig, atan_sqrt, two_link, ik;
  uint32_t dense;     // fx_dense.h: each primitive and multiply over a dense input set
  uint32_t samples;   // fx_samples.h: the search's coarse samples and their bookkeeping
  uint16_t ik_cases;  // answered by the fast path (the rest went to solve_nearest: libm differs)
};

inline uint32_t mix(uint32_t h, uint32_t v) { return h * 31u + v; }

inline Hashes run() {
  Hashes r = {0, 0, 0, 0, 0, 0, 0};
  uint32_t lcg = 7;
  auto next = [&lcg]() {
    lcg = lcg * 1664525u + 1013904223u;
    return lcg;
  };
  for (uint32_t a = 0; a < 65536u; a += 97u) {
    const fx::SinCos s = fx::sincos_q15((fx::Bam)a), c = fx::sincos_coarse((fx::Bam)a);
    r.trig = mix(mix(mix(mix(r.trig, (uint16_t)s.c), (uint16_t)s.s), (uint16_t)c.c), (uint16_t)c.s);
  }
  for (uint32_t a = 0; a < 65536u; ++a) {  // rad_of_bam's integer-built floats, every angle
    const float f = fx::rad_of_bam((fx::Bam)a);
    uint32_t bits;
    memcpy(&bits, &f, sizeof(bits));
    r.trig = mix(r.trig, bits);
  }
  for (int i = 0; i < 400; ++i) {
    const int32_t y = (int32_t)next(), x = (int32_t)next() >> (i % 24);
    const int32_t d = (int32_t)((next() >> 2) | 1u);
    r.atan_sqrt = mix(r.atan_sqrt, fx::atan2_bam(y, x));
    r.atan_sqrt = mix(r.atan_sqrt, fx::atan2_coarse((int16_t)(y >> 16), (int16_t)(x >> 16)));
    r.atan_sqrt = mix(r.atan_sqrt, fx::sqrt_u32((uint32_t)x ^ (uint32_t)y));
    r.atan_sqrt = mix(r.atan_sqrt, (uint16_t)fx::ratio_q15((int32_t)(next() % (uint32_t)d) - d / 2, d));
    r.atan_sqrt = mix(r.atan_sqrt, fx::acos_coarse((int16_t)(y >> 16)));
    r.atan_sqrt = mix(r.atan_sqrt, (uint16_t)fx::quotient_sat(y >> (i % 17), fx::divisor_of(x), (uint8_t)(i % 9)));
    int32_t fixed = 0;  // from the float of an integer: exact on both
    const bool ok = fx::fixed_of_float((float)(y >> (i % 20)) / 1024.0f, (uint8_t)(i % 8), 1L << 20, &fixed);
    r.atan_sqrt = mix(mix(r.atan_sqrt, ok), (uint32_t)fixed);
  }
  for (int i = 0; i < 400; ++i) {
    const int32_t r2 = (int32_t)(10240000u + next() % 245760000u);
    fx::Bam t2 = 0, b = 0;
    if (fx::two_link_table(r2, &t2, &b)) r.two_link = mix(mix(r.two_link, t2), b);
    fx::two_link_coarse(r2, &t2, &b);
    r.two_link = mix(mix(r.two_link, t2), b);
  }
  // Targets within reach from integer polar coordinates; current poses in binary angles.
  const ArmModel& arm = default_arm();
  for (int i = 0; i < 160; ++i) {
    const fx::SinCos u = fx::sincos_q15((fx::Bam)next());
    const int32_t radius_q4 = 16 * 60 + (int32_t)(next() % (16u * 285u));  // 60 .. 345 mm
    const float x = (float)((radius_q4 * u.c) >> 15) / 16.0f, y = (float)((radius_q4 * u.s) >> 15) / 16.0f;
    Joints cur;
    for (int k = 0; k < 4; ++k) cur.rad[k] = fx::rad_of_bam((fx::Bam)((next() % 32000u) - 16000u));
    const bool phi = i & 1;
    if (!phi) cur.rad[3] = 0.0f;
    const IkRequest req = {x, y, phi, fx::rad_of_bam((fx::Bam)next()), kAllTypes};
    const FastIkStats before = fast_ik_stats();
    const IkResult res = solve_nearest_fast(arm, req, cur, type_bit(classify(cur)));
    if (fast_ik_stats().fallbacks != before.fallbacks ||
        fast_ik_stats().exact_type_checks != before.exact_type_checks)
      continue;
    ++r.ik_cases;
    r.ik = mix(r.ik, (uint8_t)res.status);
    for (int k = 0; k < 4; ++k) r.ik = mix(r.ik, fx::bam_of_rad(res.q.rad[k]));
  }
  r.dense = dense_hash();
  r.samples = samples_hash();
  return r;
}

}  // namespace fxcases
