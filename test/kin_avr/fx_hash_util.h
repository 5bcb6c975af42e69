// What the AVR-against-native hash headers share: the mix, their inputs' generator, a Cand's
// fields (each header hashes one part of the fixed-point IK over a dense set of inputs).
#pragma once

#include <stdint.h>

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

}  // namespace fxcases
