// Closed-form psi where feasibility can change: reach, joint limits and the type boundaries.
#include "kinematics/ik_boundaries.h"

namespace redarm {
namespace kin {
namespace detail {

namespace {

struct Candidates {
  float* psi;
  int count;
  int capacity;
  void add(float v) {
    if (count < capacity && finite_f(v)) psi[count++] = wrap_angle(v);
  }
  void add_raw(float v) {  // for -pi itself, which wrapping would turn into pi
    if (count < capacity) psi[count++] = v;
  }
};

// Intersections of the circles (ax, ay, ar) and (bx, by, br); false when they do not meet.
int circle_cut(float ax, float ay, float ar, float bx, float by, float br, float px[2],
               float py[2]) {
  const float dx = bx - ax, dy = by - ay;
  const float d2 = dx * dx + dy * dy;
  if (!(d2 > 0.0f)) return 0;  // concentric (or coincident): no isolated boundary
  const float a = (ar * ar - br * br + d2) / (2.0f * d2);  // along the centre line, in units of d
  float h2 = ar * ar / d2 - a * a;                           // squared, also in units of d
  // Tangent circles are the rule, not the exception, when theta3 = 0 fixes |joint2 - T| to
  // l2 + l3: rounding must not lose that point. Extra points only split pieces, harmlessly.
  if (h2 < 0.0f) {
    if (h2 < -1e-5f) return 0;
    h2 = 0.0f;
  }
  const float h = sqrt(h2);
  px[0] = ax + a * dx - h * dy;
  py[0] = ay + a * dy + h * dx;
  px[1] = ax + a * dx + h * dy;
  py[1] = ay + a * dy - h * dx;
  return 2;
}

// psi with |P2(psi)|^2 = r2, P2 = T - l3 u(psi): |P2|^2 = A - B cos(psi - alpha).
void add_radius(Candidates* c, float a, float b, float alpha, float r2) {
  if (!(b > 0.0f)) return;
  const float k = (a - r2) / b;
  if (k > 1.0f || k < -1.0f) return;
  const float w = acos(k);
  c->add(alpha + w);
  c->add(alpha - w);
}

// P2 on the circle l2 about a fixed joint 2 and on the circle l3 about the target.
void add_joint2(Candidates* c, const ArmModel& arm, float tx, float ty, float j2x, float j2y) {
  float px[2], py[2];
  const int n = circle_cut(j2x, j2y, arm.link_mm[1], tx, ty, arm.link_mm[2], px, py);
  for (int i = 0; i < n; ++i) c->add(atan2(ty - py[i], tx - px[i]));
}

// P2 for joint 2 fixed and theta3 known: link 2 leaves joint 2 at the angle g from the line
// to the target, cos g = (l2 + l3 c3) / d and sin g = l3 s3 / d by the triangle J2-P2-T.
// Taken from theta3 rather than from circle cuts: at theta3 = 0 those circles only touch,
// and a tangent cut loses half the digits of a float.
void add_theta3(Candidates* c, float l2, float tx, float ty, float j2x, float j2y, float cg,
                float sg) {
  const float wx = tx - j2x, wy = ty - j2y;
  const float w = sqrt(wx * wx + wy * wy);
  if (!(w > 0.0f)) return;
  for (int k = 0; k < 2; ++k) {
    const float sk = k == 0 ? sg : -sg;
    const float dx = (wx * cg - wy * sk) / w, dy = (wy * cg + wx * sk) / w;
    c->add(atan2(ty - (j2y + l2 * dy), tx - (j2x + l2 * dx)));
  }
}

}  // namespace

int psi_boundaries(const ArmModel& arm, float tx, float ty, float* psi, int capacity) {
  Candidates c = {psi, 0, capacity};
  const float l1 = arm.link_mm[0], l2 = arm.link_mm[1], l3 = arm.link_mm[2];
  c.add_raw(-kPi);
  c.add_raw(kPi);
  // Reach and theta2 (both at a fixed |P2|): c2 = +-1 and c2 = cos(theta2 limit).
  const float t2 = tx * tx + ty * ty;
  const float a = t2 + l3 * l3, b = 2.0f * l3 * sqrt(t2), alpha = atan2(ty, tx);
  const float r2_of_c2[4] = {1.0f, -1.0f, cos(arm.min_rad[1]), cos(arm.max_rad[1])};
  for (int i = 0; i < 4 && !aborted(); ++i)
    add_radius(&c, a, b, alpha, l1 * l1 + l2 * l2 + 2.0f * l1 * l2 * r2_of_c2[i]);
  // theta1 at a limit (or at the wrap, pi) fixes joint 2.
  const float t1_at[3] = {arm.min_rad[0], arm.max_rad[0], kPi};
  for (int i = 0; i < 3 && !aborted(); ++i) add_joint2(&c, arm, tx, ty, l1 * cos(t1_at[i]), l1 * sin(t1_at[i]));
  // theta3 at a limit, at 0 (type change) or at the wrap fixes |joint2 - T|; joint 2 is on
  // the circle l1 about the base. Both mirror images of P2 go in: extra cuts only split pieces.
  const float t3_at[4] = {arm.min_rad[2], arm.max_rad[2], 0.0f, kPi};
  for (int i = 0; i < 4 && !aborted(); ++i) {  // the caller sees an abort and gives up
    const float c3 = cos(t3_at[i]), s3 = sin(t3_at[i]);
    const float d2 = l2 * l2 + l3 * l3 + 2.0f * l2 * l3 * c3;
    if (!(d2 > 0.0f)) continue;
    const float d = sqrt(d2);
    float jx[2], jy[2];
    const int n = circle_cut(0.0f, 0.0f, l1, tx, ty, d, jx, jy);
    // polled per cut too: a pass of this loop is about 2 ms of float work on the AVR
    for (int j = 0; j < n && !aborted(); ++j)
      add_theta3(&c, l2, tx, ty, jx[j], jy[j], (l2 + l3 * c3) / d, l3 * s3 / d);
  }
  return c.count;
}

}  // namespace detail
}  // namespace kin
}  // namespace redarm
