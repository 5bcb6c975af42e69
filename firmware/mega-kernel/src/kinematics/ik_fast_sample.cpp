// The search's sample: both elbows at a psi, coarse (table, atan2 within 2e-3 rad), keeping
// only cost, violation and type: called about ten times a solve, it is the selector's loop.
// Speed over size here: on the AVR -Os turns every constant shift into a loop.
#pragma GCC optimize("O3")
#include "kinematics/ik_fast.h"

namespace redarm {
namespace kin {
namespace fast {

__attribute__((noinline)) void sample(const FxArm& a, const Target& t, Bam psi, uint8_t elbow_mask,
                                      Sample* out) {
  int16_t px, py;
  int32_t r2;
  const uint8_t m = reaching_elbows(a, t, psi, elbow_mask, &px, &py, &r2);
  // What an elbow asked for but out of reach reads (the search reads only the elbows asked
  // for); the reached ones are written below.
  if (!(m & 1)) out->cost[0] = out->violation[0] = kNoCost;
  if (!(m & 2)) out->cost[1] = out->violation[1] = kNoCost;
  if (!m) return;
  Bam t2, beta;
  // The limits are narrowed by kCoarseMarginBam so that what passes here passes the precise
  // solve that finishes the search.
  if (!a.table) precise_two_link(a, r2, &t2, &beta);
  else if (!fx::two_link_table(r2, &t2, &beta)) fx::two_link_coarse(r2, &t2, &beta);
  const Bam ang = fx::atan2_coarse(py, px);
  const int16_t* lo = a.lo_coarse;
  const int16_t* hi = a.hi_coarse;
  const Bam q3 = t.has_phi ? (Bam)(t.phi - psi) : t.cur[3];
  const uint16_t viol3 = t.has_phi ? outside((int16_t)q3, lo[3], hi[3]) : 0;
  const uint16_t cost3 = bam_distance(q3, t.cur[3]);
  for (uint8_t e = 0; e < 2; ++e) {
    if (!((m >> e) & 1)) continue;
    const ElbowJoints j = elbow_joints(t, psi, e, ang, t2, beta, lo, hi, viol3, cost3);
    out->type[e] = j.type;
    out->violation[e] = j.violation;
    if (j.violation) {
      out->cost[e] = kNoCost;
      out->miss[e] = j.cost + 2 * j.violation;
    } else {
      out->cost[e] = j.cost;
    }
  }
}

}  // namespace fast
}  // namespace kin
}  // namespace redarm
