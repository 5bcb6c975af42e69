// The fixed-point search's state (ik_fast.cpp): its constants, the best candidates kept, and
// the search itself with its sample-and-keep step and golden section. One search at a time.
#pragma once

#include "kinematics/ik_fast.h"
#include "kinematics/ik_fast_sample.h"
#include "kinematics/kin_internal.h"

namespace redarm {
namespace kin {
namespace fast {

constexpr uint8_t kGridPoints = 6;  // psi samples spread over the reachable arcs
static_assert(kGridPoints <= 6, "div_by_small: magic numbers for 1..6");
constexpr uint8_t kSliverSteps = 14;      // golden section on the violation about the nearest miss
constexpr uint8_t kGoldenSteps = 3;  // refinement evaluations about the best sample
constexpr uint8_t kKeep = 3;         // best candidates kept for the precise solve
constexpr uint8_t kMaxPieces = 8;
constexpr uint16_t kSliverReachBam = 48;  // the coarse atan2's error (2e-3 rad) and its margin
constexpr uint8_t kPreciseSliverSteps = 5;  // halvings of 2 kSliverReachBam: to 3 binary angles
// A sliver search whose least coarse violation (summed over the joints) is at most this,
// about 0.05 rad, may have stepped over a sliver: close_in. The misses of a type that is not
// feasible at all (before a type check) are larger; closing in there cost the bench's type
// checks 15,000 cycles (10 precise solves) for nothing, and no line step needed more.
constexpr uint32_t kSliverCloseBam = 16 * kCoarseMarginBam;

// A sample worth solving precisely (finish solves it again: its psi and type are all it needs).
struct Pick {
  uint32_t cost;
  Bam psi;
  uint8_t type;
};

struct Best {
  Pick c[kKeep];
  uint8_t n;
  // least_slot unrolled for three, fields moved one by one: its struct moves were byte loops
  // on the AVR, about 45 cycles a sample. The same order: ties after those kept before.
  void offer(uint32_t cost, Bam psi, uint8_t type) {
    static_assert(kKeep == 3, "unrolled for three");
    uint8_t i = n;
    if (i < kKeep) ++n;
    else if (cost >= c[2].cost) return;
    else i = 2;
    if (i == 2 && c[1].cost > cost) move_up(1), i = 1;
    if (i == 1 && c[0].cost > cost) move_up(0), i = 0;
    c[i].cost = cost;
    c[i].psi = psi;
    c[i].type = type;
  }
  void move_up(uint8_t i) {
    c[i + 1].cost = c[i].cost;
    c[i + 1].psi = c[i].psi;
    c[i + 1].type = c[i].type;
  }
  void offer(const Cand& x) { offer(x.cost, x.psi, x.type); }
};

struct Search {
  const FxArm* a;
  SampleArm arm;  // *a's fields the samples read (load_arm)
  Target t;
  TypeMask prefer;  // types that win over the others when any is found
  bool preferred[4];  // prefer's bits by type: a variable shift loops on the AVR
  Best pref, other;
  uint16_t evals;
  uint8_t held_elbows;  // elbows whose held psi is already offered (the local path solved it)
  bool by_violation;
  // The infeasible sample that looks best (least miss_score), for the sliver search.
  uint32_t miss_score;
  Bam miss_psi;
  uint8_t miss_elbow;
  uint16_t miss_step;
  // The sliver search's least violation so far and where.
  uint32_t sliver_viol;
  Bam sliver_psi;

  // The grid's best sample so far, and its neighbours on its piece (kNoCost: none, or not
  // feasible), for the parabola about it.
  struct GridBest {
    uint32_t cost, prev, next;
    Bam psi;
    uint16_t step;
    uint8_t elbow;
  } grid;
  // k samples of the grid, from + step / 2 + j step: one call (its register saves were 95
  // cycles a sample), each kept and compared with the grid's best.
  // A copy by by_violation (false as the search runs it): its tests then constants.
  __attribute__((noinline)) void eval_run(Bam from, uint16_t step, uint8_t k, uint8_t elbows) {
    if (by_violation) run(from, step, k, elbows, true);
    else run(from, step, k, elbows, false);
  }
  __attribute__((always_inline)) void run(Bam from, uint16_t step, uint8_t k, uint8_t elbows,
                                          bool by_viol) {
    uint32_t prev0 = kNoCost, prev1 = kNoCost;  // the piece's previous sample
    bool next = false;  // the previous sample was the best: this one is its next neighbour
    Bam psi = (Bam)(from + step / 2);
    for (uint8_t j = 0; j < k; ++j, psi = (Bam)(psi + step)) {
      uint32_t c0, c1;
      eval_inline(psi, elbows, step, &c0, &c1, by_viol);
      if (next) grid.next = grid.elbow ? c1 : c0;
      // The better elbow (R on a tie) against the best: two compares, not three.
      const bool e1 = c1 < c0;
      const uint32_t c = e1 ? c1 : c0;
      next = c < grid.cost;
      if (next) {
        grid.elbow = e1 ? 1 : 0;
        grid.cost = c;
        grid.psi = psi;
        grid.step = step;
        grid.prev = grid.elbow ? prev1 : prev0;
        grid.next = kNoCost;
      }
      prev0 = c0;
      prev1 = c1;
    }
  }
  __attribute__((noinline)) void eval(Bam psi, uint8_t elbows, uint16_t step = 0) {
    uint32_t c0, c1;
    eval_inline(psi, elbows, step, &c0, &c1, by_violation);
  }
  // The sample's value per elbow (*c0, *c1): cost, or violation when by_violation; kNoCost
  // for an elbow not asked for, out of reach, or (by cost) not feasible. In registers: through
  // the search's memory they were stored and loaded back every sample.
  __attribute__((always_inline)) void eval_inline(Bam psi, uint8_t elbows, uint16_t step,
                                                  uint32_t* c0, uint32_t* c1, bool by_viol) {
    *c0 = *c1 = kNoCost;
    // A stop request makes every sample from then on "nothing". Polled every 4th sample
    // (about 0.15 ms apart; a poll with its call was some 45 cycles, 0.7 k of a far target's
    // IK): a stop that comes meanwhile costs at most three samples, and the jogs due while
    // the IK runs go out from the polls well within their 3 ms lead. "Nothing" as a sample
    // of no elbow, not a return: the way out cost the loops' registers some 250 cycles.
    const uint16_t n = (uint16_t)(evals + 1);
    evals = n;
    const uint8_t phase = (uint8_t)((uint8_t)n & 3u);  // of the low byte alone
    if (phase == 1 && detail::aborted()) elbows = 0;
    // The sample's parts inlined and each elbow kept as it is solved (through a Sample
    // struct, written and read back, it was about 100 cycles more a sample).
    SampleBase b;
    sample_base(*a, arm, t, psi, elbows, &b);
    if (b.reached & 1) *c0 = take<0>(sample_elbow<0>(arm, t, psi, b), psi, step, by_viol);
    if (b.reached & 2) *c1 = take<1>(sample_elbow<1>(arm, t, psi, b), psi, step, by_viol);
  }
  // Before the samples of a solve (search() does it): arm from *a.
  void load_arm() { sample_arm_of(*a, &arm); }
  // A feasible configuration: among the preferred types' best, or the others'.
  void keep(uint32_t cost, Bam psi, uint8_t type) {
    (preferred[type] ? pref : other).offer(cost, psi, type);
  }
  void keep(const Cand& x) { keep(x.cost, x.psi, x.type); }
  // One reached elbow of the sample just taken, by a constant index: on the AVR the fields
  // are then direct addresses, not pointers kept in the frame.
  template <uint8_t e>
  __attribute__((always_inline)) uint32_t take(const SampleElbow& j, Bam psi, uint16_t step,
                                                bool by_viol) {
    const Sum24 viol = j.violation;
    if (by_viol && viol < sliver_viol) {
      sliver_viol = viol;
      sliver_psi = psi;
    }
    if (!viol) {
      // keep, a copy of offer for each list: their fields at direct addresses, not through
      // the chosen list's pointer.
      if (preferred[j.type]) pref.offer(j.cost, psi, j.type);
      else other.offer(j.cost, psi, j.type);
    } else if (step) {
      const Sum24 miss = j.cost + 2 * viol;  // what a feasible point nearby might cost (< 2^21)
      if (miss < miss_score) {
        miss_score = miss;
        miss_psi = psi;
        miss_elbow = e;
        miss_step = step;
      }
    }
    return by_viol ? viol : viol ? kNoCost : j.cost;
  }
  // Golden section on one elbow (a mask) over [from, from + len], of the cost or violation.
  // Its samples in one loop with one sample inlined: one call's register saves for all.
  // A copy per elbow (elbow is 1 or 2, as its callers pass), the mask a constant: no test of
  // the other elbow in its samples.
  __attribute__((noinline)) void golden(Bam from, uint16_t len, uint8_t elbow, uint8_t steps) {
    if (elbow == 1) golden_of<1>(from, len, steps);
    else golden_of<2>(from, len, steps);
  }
  template <uint8_t elbow>
  __attribute__((always_inline)) void golden_of(Bam from, uint16_t len, uint8_t steps) {
    const uint8_t e = elbow == 1 ? 0 : 1;
    uint16_t lo = 0, hi = len;
    uint16_t x1 = fx::mulhi_u16_u16(len, 25033u), x2 = (uint16_t)(len - x1);
    uint32_t f1 = 0, f2 = 0;
    for (uint8_t k = 0; k < steps; ++k) {
      bool first = k != 1;  // the sample is x1's (else x2's)
      if (k >= 2) {
        if (hi - lo <= 2) return;
        if (by_violation && (f1 == 0 || f2 == 0)) return;  // in the sliver: all it wants
        first = f1 <= f2;
        if (first) {
          hi = x2, x2 = x1, f2 = f1;
          x1 = (uint16_t)(lo + fx::mulhi_u16_u16((uint16_t)(hi - lo), 25033u));
        } else {
          lo = x1, x1 = x2, f1 = f2;
          x2 = (uint16_t)(hi - fx::mulhi_u16_u16((uint16_t)(hi - lo), 25033u));
        }
      }
      uint32_t c0, c1;
      eval_inline((Bam)(from + (first ? x1 : x2)), elbow, 0, &c0, &c1, by_violation);
      const uint32_t f = e ? c1 : c0;
      if (first) f1 = f;
      else f2 = f;
    }
  }
};

extern Search g_search;  // one solve at a time (the kernel's loop); static for the addressing

}  // namespace fast
}  // namespace kin
}  // namespace redarm
