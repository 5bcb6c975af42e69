// Helpers for the kinematics tests: a seeded generator and random configurations.
#pragma once

#include <math.h>
#include <stdint.h>

#include "kinematics/kinematics.h"

namespace kintest {

using namespace redarm::kin;

constexpr float kPiF = 3.14159265358979f;

struct Rng {  // xorshift64*: the same sequence on every machine
  uint64_t s;
  explicit Rng(uint64_t seed) : s(seed * 2654435761u + 1) {}
  double uniform() {
    s ^= s >> 12;
    s ^= s << 25;
    s ^= s >> 27;
    return (double)((s * 2685821657736338717ull) >> 11) / 9007199254740992.0;
  }
  float range(float lo, float hi) { return lo + (hi - lo) * (float)uniform(); }
};

inline Joints random_joints(const ArmModel& arm, Rng* rng, bool with_t4 = false) {
  Joints q;
  for (int i = 0; i < kJointCount; ++i) q.rad[i] = rng->range(arm.min_rad[i], arm.max_rad[i]);
  if (!with_t4) q.rad[3] = 0.0f;
  return q;
}

inline float xy_error_mm(const ArmModel& arm, const Joints& q, float x, float y) {
  const Pose p = forward(arm, q);
  return hypotf(p.x_mm - x, p.y_mm - y);
}

// sum |dtheta| of the nearest solution by brute force: K samples of psi, both elbows.
inline float brute_nearest_cost(const ArmModel& arm, const IkRequest& req, const Joints& cur,
                                int k) {
  float best = 1e30f;
  for (int i = 0; i < k; ++i) {
    const float psi = -kPiF + 2.0f * kPiF * (float)i / (float)(k - 1);
    for (int e = 0; e < 2; ++e) {
      Joints q;
      if (!solve_at_psi(arm, req.x_mm, req.y_mm, psi, (Elbow)e, &q)) continue;
      q.rad[3] = req.has_phi ? wrap_angle(req.phi_rad - psi) : cur.rad[3];
      if (!within_limits(arm, q) || !(req.allowed & type_bit(classify(q)))) continue;
      const float c = joint_distance(q, cur);
      if (c < best) best = c;
    }
  }
  return best;
}

}  // namespace kintest
