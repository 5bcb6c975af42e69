// The thesis's sampled geometric IK: K orientations of link 3, both elbows, limits kept.
//
// Fast because most (psi, elbow) pairs fail a limit: each is first tested without any
// trigonometry (the directions of links 1..3 against the limit arcs, with a small margin so
// nothing feasible is rejected); atan2 runs only for the survivors, which then pass the exact
// limit test. cos/sin of psi come from one exact pair per 32 samples and a table of offsets;
// the angles of consecutive samples mostly from small turns (no atan2, see small_turn).
#include "kinematics/kin_internal.h"

namespace redarm {
namespace kin {

using detail::kPi;

namespace {

constexpr int kBlock = 32;       // samples per exact cos/sin of psi
constexpr int kExactEvery = 8;   // incremental angles between two exact atan2

}  // namespace

int solve_sampled(const ArmModel& arm, float x_mm, float y_mm, int k_samples, Solution* out,
                  int max_out) {
  if (!detail::finite_f(x_mm) || !detail::finite_f(y_mm) || k_samples < 2 || max_out < 0 ||
      (out == nullptr && max_out > 0) || !detail::arm_valid(arm))
    return -1;
  const float l1 = arm.link_mm[0], l2 = arm.link_mm[1], l3 = arm.link_mm[2];
  // The target's distance bounds |P2| for every psi: |T| - l3 <= |P2| <= |T| + l3.
  const float t = sqrt(x_mm * x_mm + y_mm * y_mm);
  const float reach_max = l1 + l2, reach_min = fabs(l1 - l2);
  if (t - l3 > reach_max * 1.000001f || t + l3 < reach_min * 0.999999f) return 0;
  if (!detail::in_limit(arm, 3, 0.0f)) return 0;  // theta4 = 0 in every sampled solution
  const detail::Arc arc1 = detail::make_arc(arm.min_rad[0], arm.max_rad[0]);
  const detail::Arc arc2 = detail::make_arc(arm.min_rad[1], arm.max_rad[1]);
  const detail::Arc arc3 = detail::make_arc(arm.min_rad[2], arm.max_rad[2]);
  const float step = 2.0f * kPi / (float)(k_samples - 1);
  // cos/sin of psi = base + j step from exact values of both: two roundings, not a drift.
  const int block = k_samples < kBlock ? k_samples : kBlock;
  float c_off[kBlock], s_off[kBlock];
  for (int j = 0; j < block; ++j) {
    c_off[j] = cos(step * (float)j);
    s_off[j] = sin(step * (float)j);
  }
  float c_base = 1.0f, s_base = 0.0f;
  struct Track {  // the last solved sample of an elbow
    int k, since;
    float t1, t2, ux, uy, c2, s2;
  } track[2] = {{-2, 0, 0, 0, 0, 0, 0, 0}, {-2, 0, 0, 0, 0, 0, 0, 0}};
  int found = 0;
  for (int k = 0; k < k_samples; ++k) {
    // linspace(-pi, pi, K): both ends included, the last one exactly pi.
    const float psi = k == k_samples - 1 ? kPi : -kPi + step * (float)k;
    const int j = k % kBlock;
    if (j == 0) {
      c_base = cos(psi);
      s_base = sin(psi);
    }
    const float c = c_base * c_off[j] - s_base * s_off[j];
    const float s = s_base * c_off[j] + c_base * s_off[j];
    const float px = x_mm - l3 * c, py = y_mm - l3 * s;
    float r2, c2, s2_abs;
    if (!detail::two_link_c2(l1, l2, px, py, &r2, &c2, &s2_abs)) continue;
    for (int e = 0; e < 2; ++e) {
      const float s2 = e == 0 ? s2_abs : -s2_abs;
      if (!detail::in_arc(arc2, c2, s2, 1e-4f)) continue;
      float cx, cy;
      detail::two_link_dir(l1, l2, px, py, c2, s2, &cx, &cy);
      if (!detail::in_arc(arc1, cx, cy, 1e-4f * r2)) continue;
      // Link 2's direction is link 1's turned by theta2; theta3 turns it onto u(psi).
      const float d2x = cx * c2 - cy * s2, d2y = cy * c2 + cx * s2;
      if (!detail::in_arc(arc3, d2x * c + d2y * s, d2x * s - d2y * c, 1e-4f * r2)) continue;
      Joints q;
      // Angles: a small turn from the same elbow's previous sample when there is one (a
      // step of psi moves each link a little), atan2 at most every kExactEvery samples.
      const float inv_r2 = 1.0f / r2;
      const float ux = cx * inv_r2, uy = cy * inv_r2;
      Track& tr = track[e];
      float turn1, turn2;
      if (tr.k == k - 1 && tr.since < kExactEvery &&
          detail::small_turn(tr.ux, tr.uy, ux, uy, &turn1) &&
          detail::small_turn(tr.c2, tr.s2, c2, s2, &turn2)) {
        q.rad[0] = detail::wrap_once(tr.t1 + turn1);
        q.rad[1] = detail::wrap_once(tr.t2 + turn2);
        ++tr.since;
      } else {
        q.rad[0] = atan2(cy, cx);
        q.rad[1] = atan2(s2, c2);
        tr.since = 0;
      }
      tr.k = k, tr.t1 = q.rad[0], tr.t2 = q.rad[1];
      tr.ux = ux, tr.uy = uy, tr.c2 = c2, tr.s2 = s2;
      q.rad[2] = wrap_angle(psi - q.rad[0] - q.rad[1]);
      q.rad[3] = 0.0f;
      if (!within_limits(arm, q)) continue;
      if (found < max_out) {
        out[found].q = q;
        out[found].type = classify(q);
        out[found].psi_rad = psi;
      }
      ++found;
    }
  }
  return found;
}

}  // namespace kin
}  // namespace redarm
