// The search's setup over a dense set, hashed: psi_at_r2, reach_arcs and sample_pieces on
// targets about the arm (|W| from 0 past the reach, r2 bounds and theta4 windows at random,
// the same and different per elbow), prepare_target on integer-built floats (the binary-angle
// cache missed and hit), and bam_of_rad over a dense set of floats. The 85 IK cases reach
// these only about 85 times each.
#pragma once

#include <stdint.h>
#include <string.h>

#include "kinematics/fx_math.h"
#include "kinematics/ik_fast.h"
#include "fx_hash_util.h"

namespace fxcases {

using namespace redarm::kin;

inline uint32_t setup_arcs_hash(uint32_t h, uint8_t n, const fast::Arc* arcs) {
  h = hash_mix(h, n);
  for (uint8_t i = 0; i < n; ++i) h = hash_mix(hash_mix(h, arcs[i].from), arcs[i].len);
  return h;
}

inline uint32_t setup_target_hash(uint32_t h, const fast::Target& t) {
  h = hash_mix(hash_mix(h, (uint16_t)t.wx), (uint16_t)t.wy);
  for (int k = 0; k < 4; ++k) h = hash_mix(h, t.cur[k]);
  h = hash_mix(hash_mix(hash_mix(h, t.psi_cur), (uint32_t)t.w2_q12), (uint32_t)t.w_q6);
  h = hash_mix(hash_mix(hash_mix(h, t.psi_w), t.has_phi), t.phi);
  return hash_mix(hash_mix(h, t.allowed), t.t4_clamped);
}

inline uint32_t setup_hash() {
  uint32_t h = 0;
  Lcg16 next = {31u};
  const fast::FxArm& base = fast::prepared_arm(default_arm());
  for (int i = 0; i < 4000; ++i) {
    fast::FxArm a = base;
    if (i & 1) {  // r2 bounds at random: within reach, out of it, empty, one elbow's only
      for (int e = 0; e < 2; ++e) {
        const int32_t lo = (int32_t)(((uint32_t)next() << 12) % 2100000000u);
        a.r2_lo[e] = (next() & 3) ? lo : 0;
        a.r2_hi[e] = lo + (int32_t)(((uint32_t)next() << 10) % 1000000000u) - 20000000;
      }
      if (i & 2) {
        a.r2_lo[1] = a.r2_lo[0];
        a.r2_hi[1] = a.r2_hi[0];
      }
    }
    if ((i & 6) == 4) {
      a.lo[3] = (int16_t)(a.lo[3] + (int16_t)(next() & 0x3FFF));
      a.hi[3] = (int16_t)(a.hi[3] - (int16_t)(next() & 0x3FFF));
    }
    if ((i & 14) == 6) a.free_mask = (uint8_t)(a.free_mask ^ 8);
    fast::Target t;
    memset(&t, 0, sizeof(t));
    random_target(next, 23500, (i % 37) == 0, &t);  // 1/64 mm; the reach is 22400
    h = hash_mix(h, fast::held_psi(a, t));
    for (int j = 0; j < 3; ++j) {
      fx::Bam bp[2] = {0x5A5A, 0x5A5A};
      const int32_t r2 = j == 0 ? a.r2_lo[j & 1] : j == 1 ? a.r2_hi[0]
                                                          : (int32_t)((uint32_t)next() << 14);
      const uint8_t n = fast::psi_at_r2(a, t, r2, bp);
      h = hash_mix(hash_mix(hash_mix(h, n), bp[0]), bp[1]);
    }
    for (int e = 0; e < 2; ++e) {
      fast::Arc arcs[2];
      memset(arcs, 0xA5, sizeof(arcs));
      h = setup_arcs_hash(h, fast::reach_arcs(a, t, a.r2_lo[e], a.r2_hi[e], arcs), arcs);
    }
    for (int j = 0; j < 3; ++j) {
      const uint16_t bound = j == 0 ? fx::kBamHalf : (uint16_t)(next() % (j == 1 ? 0x8000u : 0x800u));
      const uint8_t elbows = (uint8_t)(1u + next() % 3u);
      fast::Arc pieces[8];
      uint8_t pe[8];
      memset(pieces, 0xA5, sizeof(pieces));
      memset(pe, 0xA5, sizeof(pe));
      const uint8_t cap = (next() & 7) ? 8 : (uint8_t)(1u + next() % 3u);
      const uint8_t n = fast::sample_pieces(a, t, elbows, bound, pieces, pe, cap);
      h = setup_arcs_hash(h, n, pieces);
      for (uint8_t k = 0; k < n; ++k) h = hash_mix(h, pe[k]);
    }
  }
  // prepare_target from floats made of integers (exact on both); phi with a zero last link
  // (the wrist's sin and cos are libm's, which differ), and the cache hit by an emitted answer.
  ArmModel arm = default_arm();
  arm.link_mm[3] = 0.0f;
  const fast::FxArm& fa = fast::prepared_arm(arm);
  for (int i = 0; i < 3000; ++i) {
    const fx::SinCos u = fx::sincos_q15(next());
    const int32_t radius = (int32_t)(next() % 24000u);
    IkRequest req;
    req.x_mm = (float)((radius * u.c) >> 15) / 64.0f;
    req.y_mm = (float)((radius * u.s) >> 15) / 64.0f;
    req.has_phi = next() & 1;
    req.phi_rad = (float)(int16_t)next() / 4096.0f;
    req.allowed = (i % 53) == 0 ? (TypeMask)0 : (TypeMask)(1u + next() % 15u);
    Joints cur;
    for (int k = 0; k < 4; ++k) {
      const int16_t v = (int16_t)next();
      cur.rad[k] = (i & 3) == 3 ? (float)v / 1024.0f : (float)v / 8192.0f;
    }
    fast::Target t;
    memset(&t, 0, sizeof(t));
    bool ok = fast::prepare_target(fa, arm, req, cur, &t);
    h = hash_mix(h, ok);
    if (ok) h = setup_target_hash(h, t);
    if (!ok || (i & 1)) continue;
    fast::Cand c;
    memset(&c, 0, sizeof(c));
    for (int k = 0; k < 4; ++k) c.q[k] = (fx::Bam)(t.cur[k] + (int16_t)(next() & 0x1FF) - 0x100);
    c.type = (uint8_t)(next() & 3);
    IkResult res;
    memset(&res, 0, sizeof(res));
    h = hash_mix(h, fast::emit(fa, req, cur, t, c, &res));
    for (int k = 0; k < 4; ++k) {
      uint32_t bits;
      memcpy(&bits, &res.q.rad[k], sizeof(bits));
      h = hash_mix(h, bits);
    }
    memset(&t, 0, sizeof(t));
    ok = fast::prepare_target(fa, arm, req, res.q, &t);  // a hit when emit kept all four
    h = hash_mix(h, ok);
    if (ok) h = setup_target_hash(h, t);
  }
  // bam_of_rad over floats of every exponent it reads (below 2^-15 to beyond 256), both signs.
  for (uint32_t i = 0; i < 40000u; ++i) {
    const uint32_t bits = ((uint32_t)(100u + i % 45u) << 23) | ((uint32_t)next() << 7) |
                          (next() & 0x7Fu) | ((i & 64) ? 0x80000000u : 0u);
    float f;
    memcpy(&f, &bits, sizeof(f));
    h = hash_mix(h, fx::bam_of_rad(f));
  }
  return h;
}

}  // namespace fxcases
