// What the AVR-against-native hash headers share: the mix, their inputs' generator, a Cand's
// fields (each header hashes one part of the fixed-point IK over a dense set of inputs).
#pragma once

#include <stdint.h>

#include "kinematics/fx_math.h"
#include "kinematics/ik_fast.h"

namespace fxcases {

inline uint32_t hash_mix(uint32_t h, uint32_t v) { return h * 31u + v; }

// The inputs: a linear congruential generator in integers (float inputs would differ with libm).
struct Lcg16 {
  uint32_t state;
  uint16_t operator()() {
    state = state * 1664525u + 1013904223u;
    return (uint16_t)(state >> 16);
  }
};

// Every field of a Cand but miss_score, which a feasible one leaves as it was; with_miss for
// a producer that writes it always (evaluate).
inline uint32_t cand_hash(uint32_t h, const redarm::kin::fast::Cand& c, bool with_miss) {
  for (int k = 0; k < 4; ++k) h = hash_mix(h, c.q[k]);
  h = hash_mix(hash_mix(hash_mix(h, c.psi), (uint16_t)c.px), (uint16_t)c.py);
  h = hash_mix(hash_mix(h, c.cost), c.violation);
  if (with_miss) h = hash_mix(h, c.miss_score);
  return hash_mix(h, c.type);
}

// A target's wrist from polar coordinates (radius below radius_mod, in 1/64 mm; 0 at_origin,
// without drawing one) and a random current pose, psi and phi.
inline void random_target(Lcg16& next, uint16_t radius_mod, bool at_origin,
                          redarm::kin::fast::Target* t) {
  const redarm::kin::fx::SinCos u = redarm::kin::fx::sincos_q15(next());
  const int32_t radius = at_origin ? 0 : (int32_t)(next() % radius_mod);
  t->wx = (int16_t)((radius * u.c) >> 15);
  t->wy = (int16_t)((radius * u.s) >> 15);
  redarm::kin::fast::set_wrist_polar(t);
  for (int k = 0; k < 4; ++k) t->cur[k] = next();
  t->psi_cur = next();
  t->has_phi = next() & 1;
  t->phi = next();
}

}  // namespace fxcases
