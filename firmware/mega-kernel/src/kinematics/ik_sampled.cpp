// The thesis's sampled geometric IK: K orientations of link 3, both elbows, limits kept.
#include "kinematics/kin_internal.h"

namespace redarm {
namespace kin {

using detail::kPi;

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
  const float step = 2.0f * kPi / (float)(k_samples - 1);
  int found = 0;
  for (int k = 0; k < k_samples; ++k) {
    // linspace(-pi, pi, K): both ends included, the last one exactly pi.
    const float psi = k == k_samples - 1 ? kPi : -kPi + step * (float)k;
    const float c = cos(psi), s = sin(psi);
    for (int e = 0; e < 2; ++e) {
      Joints q;
      if (!detail::solve_at_dir(arm, x_mm, y_mm, psi, c, s, (Elbow)e, &q)) break;  // both fail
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
