// The search's coarse sample as inline parts: what both elbows share at a psi (reach, the
// two-link angles, the angle of P2, theta4) and, per elbow, its violation, cost and type.
// sample() (ik_fast_sample.cpp) and the search's own evaluate (ik_fast_search.h) are both
// built of them, the latter keeping each elbow's result as it goes rather than through a Sample.
#pragma once

#include <stddef.h>

#include "kinematics/ik_fast.h"

namespace redarm {
namespace kin {
namespace fast {

// What a coarse sample reads of the arm, held by the search at fixed addresses: through the
// FxArm's pointer every sample kept a register pair for it and computed its fields' addresses
// (the coarse limits lie beyond ldd's reach of 63 bytes).
struct SampleArm {
  // FxArm's bytes from lo_coarse to r2_hi, in its order: one copy (free_mask unread).
  int16_t lo_coarse[4], hi_coarse[4];
  uint8_t free_mask;
  int32_t r2_lo[2], r2_hi[2];
  bool table;
  int16_t l3x2;  // 2 l3 < 2^15 (prepare: (l1 + l2 + 2 l3) in 1/64 mm is at most 32000)
};
constexpr uint8_t kSampleArmRun = offsetof(SampleArm, table);
static_assert(offsetof(FxArm, r2_hi) + sizeof(FxArm::r2_hi) - offsetof(FxArm, lo_coarse) ==
                      kSampleArmRun &&
                  offsetof(FxArm, r2_lo) - offsetof(FxArm, lo_coarse) == offsetof(SampleArm, r2_lo),
              "SampleArm mirrors FxArm from lo_coarse to r2_hi");
inline void sample_arm_of(const FxArm& a, SampleArm* s) {
  copy_bytes<kSampleArmRun>(s->lo_coarse, a.lo_coarse);
  s->table = a.table;
  s->l3x2 = (int16_t)(a.l3 * 2);
}

// What both elbows of a sample share.
struct SampleBase {
  uint8_t reached;  // the elbows of the mask that reach P2
  Bam ang, t2, beta;
  uint16_t viol3, cost3;  // theta4's violation and |dtheta4|
};

// Coarse (the table even at its coarse ends, atan2 within 2e-3 rad); the limits to test
// against are a.lo_coarse / a.hi_coarse, narrowed by kCoarseMarginBam so that what passes here
// passes the precise solve that finishes the search. Nothing else is set when none reaches.
// `full` is a's arm, for the precise two-link solve of an arm off the table.
__attribute__((always_inline)) inline void sample_base(const FxArm& full, const SampleArm& a,
                                                       const Target& t, Bam psi,
                                                       uint8_t elbow_mask, SampleBase* b) {
  // p2_at and reaching_elbows with narrower multiplies (evaluate keeps them: so changed, LTO
  // inlined it into polish differently, 100 cycles more a far target): shr15(l3 c) is the
  // high word of (2 l3) c.
  const fx::SinCos u = fx::sincos_q15(psi);
  const int16_t px = (int16_t)(t.wx - fx::mulhi_s16_s16(a.l3x2, u.c));
  const int16_t py = (int16_t)(t.wy - fx::mulhi_s16_s16(a.l3x2, u.s));
  const int32_t r2 = (int32_t)((uint32_t)fx::sq_s16(px) + (uint32_t)fx::sq_s16(py));
  b->reached = elbows_within(a, r2, elbow_mask);
  if (!b->reached) return;
  if (!a.table) {
    // Through temporaries: the out-of-line solve takes their addresses, which kept all of b
    // in the frame (stored and loaded back every sample) rather than in registers.
    Bam t2, beta;
    precise_two_link(full, r2, &t2, &beta);
    b->t2 = t2;
    b->beta = beta;
  } else if (!fx::two_link_table(r2, &b->t2, &b->beta)) {
    fx::two_link_coarse(r2, &b->t2, &b->beta);
  }
  b->ang = fx::atan2_coarse(py, px);
  // theta4 = phi - psi with phi, else the current one: no violation, no move.
  if (t.has_phi) {
    const Bam q3 = (Bam)(t.phi - psi);
    b->viol3 = outside((int16_t)q3, a.lo_coarse[3], a.hi_coarse[3]);
    b->cost3 = bam_distance(q3, t.cur[3]);
  } else {
    b->viol3 = b->cost3 = 0;
  }
}

// Elbow e of a sample: evaluate's violation, cost and type (fill_elbow, ik_fast_eval.cpp;
// the search needs no angle), its sums taken joint by joint, each angle dead after its terms (all in registers; with the
// three angles first, the sums went to the frame). Sums of integers below 2^24: any order
// gives the same.
struct SampleElbow {
  uint8_t type;
  Sum24 violation, cost;
};
template <uint8_t e>
__attribute__((always_inline)) inline SampleElbow sample_elbow(const SampleArm& a, const Target& t,
                                                               Bam psi, const SampleBase& b) {
  SampleElbow j;
  const Bam q0 = e == 0 ? (Bam)(b.ang - b.beta) : (Bam)(b.ang + b.beta);
  Sum24 viol = (Sum24)b.viol3 + outside((int16_t)q0, a.lo_coarse[0], a.hi_coarse[0]);
  Sum24 cost = (Sum24)b.cost3 + bam_distance(q0, t.cur[0]);
  const Bam r = (Bam)(psi - q0);
  const Bam q1 = e == 0 ? b.t2 : (Bam)(0u - b.t2);
  viol += outside((int16_t)q1, a.lo_coarse[1], a.hi_coarse[1]);
  cost += bam_distance(q1, t.cur[1]);
  const Bam q2 = (Bam)(r - q1);
  viol += outside((int16_t)q2, a.lo_coarse[2], a.hi_coarse[2]);
  cost += bam_distance(q2, t.cur[2]);
  // The elbow decides theta2's sign (its table angle may round to 0 at full stretch).
  const bool neg3 = (int16_t)q2 < 0;
  j.type = (uint8_t)((e ? 2 : 0) | (neg3 ? 1 : 0));
  // allowed's bit for the type, by constant masks (a variable shift loops on the AVR)
  const uint8_t bit = e ? (neg3 ? 8 : 4) : (neg3 ? 2 : 1);
  if (!(t.allowed & bit)) {
    // The other sign of theta3 is wanted (when this elbow has an allowed type at all).
    viol += neg3 ? (uint16_t)(0 - (uint16_t)q2) : (uint16_t)(q2 + 1);
  }
  j.violation = viol;
  j.cost = cost;
  return j;
}

}  // namespace fast
}  // namespace kin
}  // namespace redarm
