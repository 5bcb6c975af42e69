// The fixed-point selector's type check: before the arm may change type, each psi piece
// between the closed-form boundaries where feasibility can change (ik_fast_bounds.cpp) is
// solved at its middle.
#pragma GCC optimize("O3")
// A piece's feasibility and type are the same all along it, so a middle that fails proves the
// whole piece infeasible; the grid, which steps over slivers, cannot prove that.
#include "kinematics/ik_fast.h"
#include "kinematics/kin_internal.h"

namespace redarm {
namespace kin {
namespace fast {

namespace {

void sort_bam(Bam* v, uint8_t n) {  // insertion sort: n <= kMaxBoundaries + 2
  for (uint8_t i = 1; i < n; ++i) {
    const Bam x = v[i];
    uint8_t j = i;
    for (; j > 0 && v[j - 1] > x; --j) v[j] = v[j - 1];
    v[j] = x;
  }
}

}  // namespace

uint8_t reach_miss(const FxArm& a, const Target& t, Bam psi, uint8_t e) {
  int16_t px, py;
  p2_at(a, t, psi, &px, &py);
  const int32_t r2 = fx::mul_s16_s16(px, px) + fx::mul_s16_s16(py, py);
  const int32_t out = r2 < a.r2_lo[e] ? a.r2_lo[e] - r2 : r2 > a.r2_hi[e] ? r2 - a.r2_hi[e] : 0;
  const int32_t unit = 2 * ((px < 0 ? -(int32_t)px : px) + (py < 0 ? -(int32_t)py : py)) + 64;
  return out >= 255 * unit ? 255 : (uint8_t)(out / unit);
}

uint8_t distinct_boundaries(const FxArm& a, const Target& t, Bam* b) {
  uint8_t n = psi_boundaries_fx(a, t, b, kMaxBoundaries);
  if (t.has_phi && !(a.free_mask & 8)) {  // theta4 = phi - psi meets its limits
    b[n++] = (Bam)(t.phi - (Bam)a.hi[3]);
    b[n++] = (Bam)(t.phi - (Bam)a.lo[3]);
  }
  sort_bam(b, n);
  if (n == 0) b[n++] = 0;  // no boundary at all: the whole circle is one piece
  uint8_t m = 1;  // one piece per distinct boundary (binary angles: ties repeat)
  for (uint8_t i = 1; i < n; ++i) {
    if (b[i] != b[m - 1]) b[m++] = b[i];
  }
  return m;
}

uint8_t feasible_midpoints(const FxArm& a, const Target& t,
                           uint8_t elbow_mask, Cand* out, uint8_t cap, uint32_t* least_violation) {
  *least_violation = kNoCost;
  Bam b[kMaxBoundaries + 2];
  const uint8_t m = distinct_boundaries(a, t, b);
  if (detail::aborted()) return 0;
  uint8_t kept = 0;  // out[0..kept): the least costly feasible middles
  for (uint8_t i = 0; i < m; ++i) {
    if (detail::aborted()) return 0;
    Cand r[2];
    const Bam mid = piece_middle(b, m, i);
    evaluate(a, t, mid, elbow_mask, r);
    for (uint8_t e = 0; e < 2; ++e) {
      if (!((elbow_mask >> e) & 1)) continue;
      if (r[e].cost != kNoCost) {
        const uint8_t slot = least_slot(out, &kept, cap, r[e].cost);
        if (slot < cap) out[slot] = r[e];
      } else if (r[e].violation != kNoCost) {
        if (r[e].violation < *least_violation) *least_violation = r[e].violation;
      } else if (kept == 0 && reach_miss(a, t, mid, e) <= 4) {
        // Out of reach by the rounding of 1/64 mm: the stretched arm's sliver, where theta2
        // is within about 0.01 rad of 0; only the float selector resolves it.
        *least_violation = 0;
      }
    }
  }
  return kept;
}

}  // namespace fast

IkStatus feasible_types_fast(const ArmModel& arm, float x_mm, float y_mm, TypeMask* types) {
  detail::abort_reset();
  *types = 0;
  const fast::FxArm& a = fast::prepared_arm(arm);
  const IkRequest req = {x_mm, y_mm, false, 0.0f, kAllTypes};
  const Joints zero = {{0.0f, 0.0f, 0.0f, 0.0f}};
  fast::Target t;
  // What the fixed point cannot hold (an odd arm, bad input, a wrist out of its reach) and
  // theta4 = 0 outside its limits: feasible_psi answers, and says why.
  if (a.usable && detail::in_limit(arm, 3, 0.0f) && fast::prepare_target(a, arm, req, zero, &t)) {
    fast::Bam b[fast::kMaxBoundaries + 2];
    const uint8_t m = fast::distinct_boundaries(a, t, b);
    TypeMask unsure = 0;  // types a middle missed by a hair: perhaps a sliver binary angles miss
    for (uint8_t i = 0; i < m; ++i) {
      if (detail::aborted()) return IkStatus::Aborted;
      const fast::Bam mid = fast::piece_middle(b, m, i);
      fast::Cand r[2];
      fast::evaluate(a, t, mid, 3, r);
      for (uint8_t e = 0; e < 2; ++e) {
        const TypeMask elbow_types = e ? 0x0C : 0x03;  // LR, LL : RR, RL
        if (r[e].cost != fast::kNoCost) *types = (TypeMask)(*types | type_bit((SolutionType)r[e].type));
        else if (r[e].violation != fast::kNoCost) {
          if (r[e].violation <= fast::kSliverBam) unsure = (TypeMask)(unsure | type_bit((SolutionType)r[e].type));
        } else if ((elbow_types & ~(*types | unsure)) && fast::reach_miss(a, t, mid, e) <= 4) {
          unsure = (TypeMask)(unsure | elbow_types);  // out of reach by the rounding
        }
      }
    }
    // None at all: feasible_psi says whether out of reach or of the limits.
    if (*types && !(unsure & ~*types)) return IkStatus::Ok;
  }
  *types = 0;
  PsiIntervals iv;
  const IkStatus s = feasible_psi(arm, x_mm, y_mm, &iv);
  for (uint8_t ty = 0; ty < 4 && s == IkStatus::Ok; ++ty) {
    if (iv.count[ty]) *types = (TypeMask)(*types | type_bit((SolutionType)ty));
  }
  return s;
}

}  // namespace kin
}  // namespace redarm
