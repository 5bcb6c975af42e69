// Helpers shared by the kinematics sources (not part of the API).
#pragma once

#include <math.h>
#include <stdint.h>
#include <string.h>

#include "kinematics/kinematics.h"

namespace redarm {
namespace kin {
namespace detail {

constexpr float kPi = 3.14159265358979f;
constexpr float kTwoPi = 6.28318530717959f;

// The abort poll (ik_abort.cpp): true once it has asked to stop, until abort_reset(), which
// every public selector calls first.
bool aborted();
void abort_reset();

// False for NaN and +-inf (exponent all ones): by the bits, a few cycles where the AVR's
// soft-float compares cost about 50 each.
inline bool finite_f(float v) {
  uint32_t bits;
  memcpy(&bits, &v, sizeof(bits));
  return (bits & 0x7F800000u) != 0x7F800000u;
}

// The two-link l1/l2 problem for the end of link 2 at (px, py), one elbow, no limits:
// theta1, theta2 and the joint-2 position. False when |P2| is out of the annulus.
struct TwoLink {
  float t1_rad, t2_rad;
  float j2x_mm, j2y_mm;  // joint 2 (end of link 1)
};
bool two_link(const ArmModel& arm, float px_mm, float py_mm, Elbow elbow, TwoLink* out);

// The part of two_link without atan2, split so the samplers can reject cheaply and share the
// elbow-independent half: c2 and |s2| from |P2|^2 (false when out of reach), then per elbow
// (cx, cy) = |P2|^2 times the direction of link 1, so that theta1 = atan2(cy, cx).
inline bool two_link_c2(float l1, float l2, float px_mm, float py_mm, float* r2, float* c2_out,
                        float* s2_abs) {
  *r2 = px_mm * px_mm + py_mm * py_mm;
  float c2 = (*r2 - l1 * l1 - l2 * l2) * (0.5f / (l1 * l2));
  // A few ulps of slack: a fully stretched or folded arm rounds to |c2| = 1 + 1e-7.
  if (!(c2 <= 1.000001f && c2 >= -1.000001f)) return false;  // NaN lands here too
  if (c2 > 1.0f) c2 = 1.0f;
  if (c2 < -1.0f) c2 = -1.0f;
  *c2_out = c2;
  *s2_abs = sqrt(1.0f - c2 * c2);
  return true;
}

// theta1 = atan2(P2) - atan2(l2 s2, l1 + l2 c2), folded into one atan2 (one call fewer on the
// AVR) and already within (-pi, pi]. |(k1, k2)| = |P2|.
inline void two_link_dir(float l1, float l2, float px_mm, float py_mm, float c2, float s2,
                         float* cx, float* cy) {
  const float k1 = l1 + l2 * c2, k2 = l2 * s2;
  *cy = py_mm * k1 - px_mm * k2;
  *cx = px_mm * k1 + py_mm * k2;
}

// asin(y) for |y| <= 0.2 to 2e-8: the angle between two unit vectors from their cross product.
inline float small_asin(float y) {
  const float y2 = y * y;
  if (y2 < 2.5e-3f) return y * (1.0f + y2 * (1.0f / 6.0f + y2 * (3.0f / 40.0f)));  // |y| < 0.05
  return y * (1.0f + y2 * (1.0f / 6.0f + y2 * (3.0f / 40.0f + y2 * (5.0f / 112.0f))));
}

// The angle from unit vector a to unit vector b when it is small; false when it is not.
inline bool small_turn(float ax, float ay, float bx, float by, float* angle) {
  const float cr = ax * by - ay * bx;
  if (cr > 0.2f || cr < -0.2f || !(ax * bx + ay * by > 0.0f)) return false;
  *angle = small_asin(cr);
  return true;
}

// A joint's range [min, max] as unit vectors, for "is this direction inside?" tests without
// atan2 (the samplers test most candidates this way and solve only the survivors).
struct Arc {
  float c_min, s_min, c_max, s_max;
  float span;
};
inline Arc make_arc(float min, float max) {
  Arc a = {cos(min), sin(min), cos(max), sin(max), max - min};
  return a;
}
// Whether the direction (c, s) (of any length) lies in the arc, up to eps (in units of that
// length): eps > 0 keeps doubtful cases for an exact test, eps = 0 decides.
inline bool in_arc(const Arc& a, float c, float s, float eps) {
  if (a.span >= 2.0f * kPi - 1e-3f) return true;
  const float from_min = a.c_min * s - a.s_min * c;  // cross(u_min, d): > 0 when d is past min
  const float to_max = c * a.s_max - s * a.c_max;    // cross(d, u_max): > 0 when d is before max
  if (a.span <= kPi) return from_min >= -eps && to_max >= -eps;
  return !(from_min < -eps && to_max < -eps);  // the complement arc is the short one
}

// solve_at_psi with cos/sin of psi already known (the samplers share them).
bool solve_at_dir(const ArmModel& arm, float x_mm, float y_mm, float psi_rad, float cos_psi,
                  float sin_psi, Elbow elbow, Joints* q);

// wrap_angle for a value at most one turn off (sums of two wrapped angles): compares only.
inline float wrap_once(float a) {
  if (a > kPi) return a - kTwoPi;
  if (a <= -kPi) return a + kTwoPi;
  return a;
}

inline bool in_limit(const ArmModel& arm, int i, float v) {
  return v >= arm.min_rad[i] && v <= arm.max_rad[i];
}

// The wrist (joint 4) target for a tool target: the tool minus l4 along phi.
inline void wrist_target(const ArmModel& arm, float x_mm, float y_mm, bool has_phi, float phi_rad,
                         float* wx, float* wy) {
  *wx = x_mm;
  *wy = y_mm;
  if (has_phi && arm.link_mm[3] != 0.0f) {
    *wx -= arm.link_mm[3] * cos(phi_rad);
    *wy -= arm.link_mm[3] * sin(phi_rad);
  }
}

// Links finite and >= 0 (l1, l2 > 0), limits finite and ordered. Written as ranges (NaN fails
// every compare) because each call of the selector checks it.
inline bool arm_valid(const ArmModel& arm) {
  for (int i = 0; i < kJointCount; ++i) {
    if (!(arm.link_mm[i] >= 0.0f && arm.link_mm[i] < 1.0e6f)) return false;
    if (!(arm.min_rad[i] >= -1.0e3f && arm.max_rad[i] <= 1.0e3f && arm.min_rad[i] <= arm.max_rad[i]))
      return false;
  }
  return arm.link_mm[0] > 0.0f && arm.link_mm[1] > 0.0f;
}

}  // namespace detail
}  // namespace kin
}  // namespace redarm
