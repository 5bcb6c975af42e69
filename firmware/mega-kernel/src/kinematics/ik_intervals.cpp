// Closed-form feasible psi intervals per type: sorted boundaries, each piece tested once.
#include "kinematics/ik_boundaries.h"

namespace redarm {
namespace kin {

using detail::kPi;

namespace {

void sort_floats(float* v, int n) {  // insertion sort: n <= 40
  for (int i = 1; i < n; ++i) {
    const float x = v[i];
    int j = i - 1;
    while (j >= 0 && v[j] > x) {
      v[j + 1] = v[j];
      --j;
    }
    v[j + 1] = x;
  }
}

void clear(PsiIntervals* out) {
  for (int t = 0; t < 4; ++t) out->count[t] = 0;
}

// Adds [a, b] to type t, joining it to the type's last interval when they touch.
void append(PsiIntervals* out, int t, float a, float b) {
  const int n = out->count[t];
  if (n > 0 && out->items[t][n - 1].to_rad == a) {
    out->items[t][n - 1].to_rad = b;
    return;
  }
  if (n >= kMaxIntervalsPerType) {
    // Never seen with sane limits; keep the set a superset's hull rather than lose coverage.
    out->items[t][n - 1].to_rad = b;
    return;
  }
  out->items[t][n].from_rad = a;
  out->items[t][n].to_rad = b;
  out->count[t] = (uint8_t)(n + 1);
}

}  // namespace

namespace detail {

bool limits123(const ArmModel& arm, const Joints& q) {
  return in_limit(arm, 0, q.rad[0]) && in_limit(arm, 1, q.rad[1]) && in_limit(arm, 2, q.rad[2]);
}

// Within the limits up to rounding: for isolated points, found on a limit or the reach edge.
bool limits123_loose(const ArmModel& arm, const Joints& q) {
  for (int i = 0; i < 3; ++i) {
    if (!(q.rad[i] >= arm.min_rad[i] - 1e-5f && q.rad[i] <= arm.max_rad[i] + 1e-5f)) return false;
  }
  return true;
}

IkStatus feasible_psi_123(const ArmModel& arm, float x_mm, float y_mm, PsiIntervals* out) {
  clear(out);
  const float l1 = arm.link_mm[0], l2 = arm.link_mm[1], l3 = arm.link_mm[2];
  const float t = sqrt(x_mm * x_mm + y_mm * y_mm);
  const float l_max = l1 > l2 ? (l1 > l3 ? l1 : l3) : (l2 > l3 ? l2 : l3);
  const float d_min = 2.0f * l_max - (l1 + l2 + l3);
  if (t > (l1 + l2 + l3) * 1.000001f || t < d_min * 0.999999f) return IkStatus::Unreachable;

  float psi[kMaxBoundaries];
  int n = psi_boundaries(arm, x_mm, y_mm, psi, kMaxBoundaries);
  if (aborted()) return IkStatus::Aborted;
  sort_floats(psi, n);
  int m = 1;  // repeated boundaries (closer than 1e-6) make no piece of their own
  for (int i = 1; i < n; ++i) {
    if (psi[i] - psi[m - 1] > 1e-6f) psi[m++] = psi[i];
  }
  n = m;
  // Type of each piece per elbow (-1: infeasible), tested at its midpoint by directions only
  // (no atan2: a midpoint lies well inside its piece, away from every limit it could meet).
  const Arc arc1 = make_arc(arm.min_rad[0], arm.max_rad[0]);
  const Arc arc2 = make_arc(arm.min_rad[1], arm.max_rad[1]);
  const Arc arc3 = make_arc(arm.min_rad[2], arm.max_rad[2]);
  int8_t piece[kMaxBoundaries][2];
  for (int i = 0; i + 1 < n; ++i) {
    if (aborted()) {
      clear(out);
      return IkStatus::Aborted;
    }
    piece[i][0] = piece[i][1] = -1;
    const float mid = 0.5f * (psi[i] + psi[i + 1]);
    const float c = cos(mid), s = sin(mid);
    const float px = x_mm - l3 * c, py = y_mm - l3 * s;
    float r2, c2, s2_abs;
    if (!two_link_c2(l1, l2, px, py, &r2, &c2, &s2_abs)) continue;
    for (int e = 0; e < 2; ++e) {
      const float s2 = e == 0 ? s2_abs : -s2_abs;
      float cx, cy;
      two_link_dir(l1, l2, px, py, c2, s2, &cx, &cy);
      const float d2x = cx * c2 - cy * s2, d2y = cy * c2 + cx * s2;  // link 2, length r2
      const float c3 = d2x * c + d2y * s, s3 = d2x * s - d2y * c;    // theta3, length r2
      if (!in_arc(arc2, c2, s2, 0.0f) || !in_arc(arc1, cx, cy, 0.0f) || !in_arc(arc3, c3, s3, 0.0f))
        continue;
      const int l2_bit = (e == 1 && s2 < 0.0f) ? 2 : 0;  // theta2 = -0 counts as R
      piece[i][e] = (int8_t)(l2_bit + (s3 < 0.0f ? 1 : 0));
    }
  }
  bool any = false;
  for (int i = 0; i < n; ++i) {
    for (int e = 0; e < 2; ++e) {
      // Polled: where nothing is feasible every boundary is such a point, each a solve of
      // ~1 ms on the AVR, 35 ms in all for a refused target
      if (aborted()) {
        clear(out);
        return IkStatus::Aborted;
      }
      // A boundary with nothing feasible on either side may still be one isolated
      // configuration (the stretched arm at full reach): test the point itself.
      const bool left = i > 0 && piece[i - 1][e] >= 0, right = i + 1 < n && piece[i][e] >= 0;
      if (!left && !right) {
        Joints q;
        if (solve_at_psi(arm, x_mm, y_mm, psi[i], (Elbow)e, &q) && limits123_loose(arm, q)) {
          append(out, (int)classify(q), psi[i], psi[i]);
          any = true;
        }
      }
      if (right) {
        append(out, piece[i][e], psi[i], psi[i + 1]);
        any = true;
      }
    }
  }
  return any ? IkStatus::Ok : IkStatus::OutOfLimits;
}

}  // namespace detail

IkStatus feasible_psi(const ArmModel& arm, float x_mm, float y_mm, PsiIntervals* out) {
  detail::abort_reset();
  if (out == nullptr) return IkStatus::InvalidInput;
  clear(out);
  if (!detail::finite_f(x_mm) || !detail::finite_f(y_mm) || !detail::arm_valid(arm))
    return IkStatus::InvalidInput;
  const IkStatus s = detail::feasible_psi_123(arm, x_mm, y_mm, out);
  if (s == IkStatus::Ok && !detail::in_limit(arm, 3, 0.0f)) {  // theta4 = 0, as when sampled
    clear(out);
    return IkStatus::OutOfLimits;
  }
  return s;
}

}  // namespace kin
}  // namespace redarm
