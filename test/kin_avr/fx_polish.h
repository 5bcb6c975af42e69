// The polish's steps over a dense set, hashed: frac7_u16 (x_of's division, asm on the AVR)
// over divisors and remainders, mulsh15_s16 and neg_if_neg (asm too), and rates_at, polish
// and polish_twice on precise solves of random targets, poses and limits (the 85 IK cases
// reach the polish only about 100 times).
#pragma once

#include <stdint.h>
#include <string.h>

#include "kinematics/fx_math.h"
#include "kinematics/fx_shift.h"
#include "kinematics/ik_fast.h"
#include "fx_hash_util.h"

namespace fxcases {

using namespace redarm::kin;

inline uint32_t polish_hash() {
  uint32_t h = 0;
  Lcg16 next = {29u};
  for (uint16_t d = 1; d < 0x8000u; d = (uint16_t)(d + 1u + (d >> 5))) {
    const uint16_t rems[4] = {0, (uint16_t)(d - 1u), (uint16_t)(d >> 1), (uint16_t)(next() % d)};
    for (int k = 0; k < 4; ++k) h = hash_mix(h, fx::frac7_u16(rems[k], d));
  }
  // mulsh15_s16 and neg_if_neg (asm on the AVR): the ends of the range and random pairs.
  const int16_t ends[6] = {-32768, -32767, -1, 0, 1, 32767};
  for (int i = 0; i < 6; ++i)
    for (int k = 0; k < 6; ++k)
      h = hash_mix(hash_mix(h, (uint16_t)fx::mulsh15_s16(ends[i], ends[k])),
                     (uint16_t)fx::neg_if_neg(ends[i], ends[k]));
  uint32_t lcg2 = 41;  // its own sequence: the cases below stay those of before
  for (int i = 0; i < 4000; ++i) {
    lcg2 = lcg2 * 1664525u + 1013904223u;
    const int16_t x = (int16_t)(lcg2 >> 16), y = (int16_t)lcg2;
    h = hash_mix(hash_mix(h, (uint16_t)fx::mulsh15_s16(x, y)), (uint16_t)fx::neg_if_neg(x, y));
  }
  const fast::FxArm& base = fast::prepared_arm(default_arm());
  for (int i = 0; i < 1200; ++i) {
    fast::FxArm a = base;
    if (i & 1) a.table = false;
    if ((i & 6) == 2) {
      for (int k = 0; k < 4; ++k) {
        a.lo[k] = (int16_t)(a.lo[k] + (int16_t)(next() & 0x1FFF));
        a.hi[k] = (int16_t)(a.hi[k] - (int16_t)(next() & 0x1FFF));
      }
    }
    fast::Target t;
    memset(&t, 0, sizeof(t));
    random_target(next, 23000, false, &t);  // 1/64 mm; the reach is 22400
    t.allowed = (next() & 1) ? kAllTypes : (TypeMask)(1u + next() % 15u);
    const fx::Bam psi = (fx::Bam)(t.psi_cur + (int16_t)(next() & 0x3FFF) - 0x2000);
    for (uint8_t e = 0; e < 2; ++e) {
      fast::Cand c;
      if (!fast::evaluate_elbow(a, t, psi, e, &c)) continue;
      int16_t rate[4];
      fast::rates_at(a, t, c, rate);
      for (int k = 0; k < 4; ++k) h = hash_mix(h, (uint16_t)rate[k]);
      fast::Cand once = c;
      h = hash_mix(h, fast::polish(a, t, &once));
      fast::polish_twice(a, t, &c);
      h = cand_hash(cand_hash(h, once, false), c, false);
    }
  }
  return h;
}

}  // namespace fxcases
