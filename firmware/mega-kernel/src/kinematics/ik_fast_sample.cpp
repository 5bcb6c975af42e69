// The search's sample: both elbows at a psi, coarse (table, atan2 within 2e-3 rad), keeping
// only cost, violation and type: called about ten times a solve, it is the selector's loop.
// Speed over size here: on the AVR -Os turns every constant shift into a loop.
#pragma GCC optimize("O3")
#include "kinematics/ik_fast_sample.h"

namespace redarm {
namespace kin {
namespace fast {

namespace {

template <uint8_t e>
void put(const SampleElbow& j, Sample* out) {
  out->type[e] = j.type;
  out->violation[e] = j.violation;
  if (j.violation) {
    out->cost[e] = kNoCost;
    out->miss[e] = j.cost + 2 * j.violation;
  } else {
    out->cost[e] = j.cost;
  }
}

}  // namespace

__attribute__((noinline)) void sample(const FxArm& a, const Target& t, Bam psi, uint8_t elbow_mask,
                                      Sample* out) {
  SampleArm sa;
  sample_arm_of(a, &sa);
  SampleBase b;
  sample_base(a, sa, t, psi, elbow_mask, &b);
  // What an elbow asked for but out of reach reads (the search reads only the elbows asked
  // for); the reached ones are written below.
  if (!(b.reached & 1)) out->cost[0] = out->violation[0] = kNoCost;
  if (!(b.reached & 2)) out->cost[1] = out->violation[1] = kNoCost;
  if (b.reached & 1) put<0>(sample_elbow<0>(sa, t, psi, b), out);
  if (b.reached & 2) put<1>(sample_elbow<1>(sa, t, psi, b), out);
}

}  // namespace fast
}  // namespace kin
}  // namespace redarm
