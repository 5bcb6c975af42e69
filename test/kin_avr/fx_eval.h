// fast::evaluate over a dense set of targets, psi and elbow masks, hashed: every field of
// both Cands (each prefilled with a pattern, so a store added or left out shows too).
#pragma once

#include <stdint.h>
#include <string.h>

#include "kinematics/fx_math.h"
#include "kinematics/ik_fast.h"
#include "fx_hash_util.h"

namespace fxcases {

using namespace redarm::kin;

// Targets are built in integers (no float: libm differs between the AVR and natively): the
// wrist from polar coordinates up to past the reach, random current poses, phi and allowed
// types; the arm as prepared, without its two-link table (the precise solve every time), and
// with limits narrowed at random.
inline uint32_t eval_hash() {
  uint32_t h = 0;
  Lcg16 next = {13u};
  const fast::FxArm& base = fast::prepared_arm(default_arm());
  for (uint8_t variant = 0; variant < 4; ++variant) {
    fast::FxArm a = base;
    if (variant & 1) a.table = false;
    if (variant & 2) {
      for (int k = 0; k < 4; ++k) {
        a.lo[k] = (int16_t)(a.lo[k] + (int16_t)(next() & 0x1FFF));
        a.hi[k] = (int16_t)(a.hi[k] - (int16_t)(next() & 0x1FFF));
      }
    }
    for (int i = 0; i < 250; ++i) {
      fast::Target t;
      memset(&t, 0, sizeof(t));
      random_target(next, 23500, false, &t);  // 1/64 mm; the reach is 22400
      t.allowed = (TypeMask)(1u + next() % 15u);
      for (int j = 0; j < 40; ++j) {
        const fx::Bam psi = (j & 7) == 7 ? (fx::Bam)(t.psi_w + (next() & 0x3FF)) : next();
        const uint8_t mask = (uint8_t)(next() & 3);
        fast::Cand out[2];
        memset(out, 0xA5, sizeof(out));
        const uint8_t n = fast::evaluate(a, t, psi, mask, out);
        h = cand_hash(cand_hash(hash_mix(h, n), out[0], true), out[1], true);
      }
    }
  }
  return h;
}

}  // namespace fxcases
