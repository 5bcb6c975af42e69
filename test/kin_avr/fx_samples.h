// The search's coarse sample over many inputs, hashed: fast::sample and the search's own
// sampling (eval_run, golden and their bookkeeping) must give the AVR the native bits.
#pragma once

#include <stdint.h>
#include <string.h>

#include "kinematics/ik_fast.h"
#include "fx_hash_util.h"
#include "kinematics/ik_fast_search.h"
#include "kinematics/kinematics.h"
#include "fx_dense.h"

namespace fxcases {

using namespace redarm::kin;

// The default arm (its two-link table) and one off the table with asymmetric limits and a
// free theta4 (the precise two-link solve, other reach bounds).
inline const ArmModel& odd_arm() {
  static const ArmModel arm = {{140.0f, 110.0f, 90.0f, 0.0f},
                               150.0f,
                               {-2.0f, -2.5f, -1.2f, -3.14159265f},
                               {2.0f, 0.5f, 2.6f, 3.14159265f}};
  return arm;
}

// A target in integers: the wrist anywhere up to a little past reach, any current pose.
template <typename Next>
inline void sample_target(const fast::FxArm& a, Next& next, fast::Target* t) {
  memset(t, 0, sizeof(*t));
  const fx::SinCos u = fx::sincos_q15((fx::Bam)next());
  const int16_t radius = (int16_t)(next() % (uint32_t)(a.reach_q6 + 96));
  t->wx = fast::shr15(fx::mul_s16_s16(radius, u.c));
  t->wy = fast::shr15(fx::mul_s16_s16(radius, u.s));
  fast::set_wrist_polar(t);
  for (int k = 0; k < 4; ++k) t->cur[k] = (fx::Bam)next();
  t->psi_cur = (fx::Bam)(t->cur[0] + t->cur[1] + t->cur[2]);
  t->has_phi = next() & 1;
  t->phi = (fx::Bam)next();
  t->allowed = (next() & 1) ? kAllTypes : (TypeMask)(1u + next() % 15u);
}

// Mostly about the wrist's direction, where P2 is within reach for a far wrist; else anywhere.
template <typename Next>
inline fx::Bam sample_psi(const fast::Target& t, Next& next) {
  const uint32_t r = next();
  return (r & 3) ? (fx::Bam)(t.psi_w + (r >> 2) % 0x6000u - 0x3000u) : (fx::Bam)(r >> 2);
}

// What a sample leaves for the search (last[] is the grid's and golden section's scratch).
inline uint32_t search_state(uint32_t h, const fast::Search& s) {
  const fast::Best* bs[2] = {&s.pref, &s.other};
  for (const fast::Best* b : bs) {
    h = hash_mix(h, b->n);
    for (uint8_t i = 0; i < b->n; ++i)
      h = hash_mix(hash_mix(hash_mix(h, b->c[i].cost), b->c[i].psi), b->c[i].type);
  }
  h = hash_mix(hash_mix(hash_mix(h, s.miss_score), s.miss_psi), s.miss_elbow);
  h = hash_mix(hash_mix(hash_mix(h, s.miss_step), s.sliver_viol), s.sliver_psi);
  h = hash_mix(hash_mix(hash_mix(h, s.grid.cost), s.grid.prev), s.grid.next);
  h = hash_mix(hash_mix(hash_mix(h, s.grid.psi), s.grid.step), s.grid.elbow);
  return hash_mix(h, s.evals);
}

// The abort poll for the samples after a stop request: true after polls_before_stop polls.
inline uint8_t& polls_before_stop() {
  static uint8_t n;
  return n;
}
inline bool stop_after_polls() {
  uint8_t& n = polls_before_stop();
  if (!n) return true;
  --n;
  return false;
}

inline uint32_t samples_hash() {
  uint32_t h = 0, lcg = 23;
  auto next = [&lcg]() {
    lcg = lcg * 1664525u + 1013904223u;
    return lcg >> 8;
  };
  // The sample's inline helpers against the multiplies they replace (fx_dense.h checks those
  // against the native bits): the hash moves only on a difference.
  for (uint32_t x = 0; x < 65536u; ++x)
    if (fx::sq_s16((int16_t)x) != fx::mul_s16_s16((int16_t)x, (int16_t)x)) h ^= 0x5A5A0000u ^ x;
  for (uint32_t i = 0; i < 65536u; ++i) {  // every pair of high bytes, with varied low bytes
    const int16_t x = (int16_t)dense_u16((uint16_t)i);
    const int16_t y = (int16_t)dense_u16((uint16_t)(i >> 8 | (i * 97u) << 8));
    if (fx::mulhi_s16_s16(x, y) != (int16_t)(fx::mul_s16_s16(x, y) >> 16)) h ^= 0xA5A50000u ^ i;
  }
  for (uint32_t x = 0; x < 65536u; ++x)
    for (uint8_t k = 1; k <= 6; ++k)
      if (fast::div_by_small((uint16_t)x, k) != x / k) h ^= 0x3C3C0000u ^ x ^ (uint32_t)k << 24;
  const ArmModel* arms[2] = {&default_arm(), &odd_arm()};
  for (uint8_t ai = 0; ai < 2; ++ai) {
    const fast::FxArm& a = fast::prepared_arm(*arms[ai]);
    h = hash_mix(h, a.usable | a.table << 1);
    for (int i = 0; i < 200; ++i) {
      fast::Target t;
      sample_target(a, next, &t);
      // fast::sample: every elbow mask at random psi.
      for (int j = 0; j < 160; ++j) {
        const fx::Bam psi = sample_psi(t, next);
        const uint8_t mask = (uint8_t)(1 + j % 3);
        fast::Sample o;
        fast::sample(a, t, psi, mask, &o);
        for (uint8_t e = 0; e < 2; ++e) {
          if (!((mask >> e) & 1)) continue;
          h = hash_mix(hash_mix(h, o.cost[e]), o.violation[e]);
          if (o.violation[e] != fast::kNoCost) h = hash_mix(h, o.type[e]);
          if (o.violation[e] != 0 && o.violation[e] != fast::kNoCost) h = hash_mix(h, o.miss[e]);
        }
      }
      // The search's grid runs and golden sections, state carried from run to run.
      fast::Search& s = fast::g_search;
      s.a = &a;
      s.load_arm();
      s.t = t;
      s.prefer = (TypeMask)(1u + next() % 15u);
      for (uint8_t k = 0; k < 4; ++k) s.preferred[k] = (s.prefer >> k) & 1;
      s.pref.n = s.other.n = 0;
      s.evals = (uint16_t)next();
      s.miss_score = s.sliver_viol = fast::kNoCost;
      s.miss_psi = s.sliver_psi = 0;
      s.miss_elbow = 0;
      s.miss_step = 0;
      s.grid.cost = s.grid.prev = s.grid.next = fast::kNoCost;
      s.grid.psi = s.grid.step = 0;
      s.grid.elbow = 0;
      const bool stop = (i & 7) == 3;  // a stop request after a few polls: nothing after it
      if (stop) {
        polls_before_stop() = (uint8_t)(next() % 6);
        set_ik_abort_poll(stop_after_polls);
      }
      for (int j = 0; j < 6; ++j) {
        s.by_violation = (next() & 7) == 0;
        const uint8_t k = (uint8_t)(1 + next() % 6), elbows = (uint8_t)(1 + next() % 3);
        const uint16_t step = (uint16_t)(1 + next() % 0x3000u);
        s.eval_run(sample_psi(t, next), step, k, elbows);
        h = search_state(h, s);
        s.golden(sample_psi(t, next), (uint16_t)(next() % 0x4000u), (uint8_t)(1 + (j & 1)),
                 (uint8_t)(3 + next() % 12));
        h = search_state(h, s);
        s.eval(sample_psi(t, next), elbows, (uint16_t)(next() & 0xFF));
        h = search_state(h, s);
      }
      if (stop) set_ik_abort_poll(nullptr);
    }
  }
  return h;
}

}  // namespace fxcases
