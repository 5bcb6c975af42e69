// The last solution's link directions, kept so the next nearby solve needs no trigonometry.
#pragma once

#include "kinematics/ik_select.h"

namespace redarm {
namespace kin {
namespace detail {

// Not reentrant (one cache): the kernel's motion loop is its only hot caller, and a cache
// that does not match the current configuration only costs the sin/cos of rebuilding it.
struct TrackGeometry {
  float q[3];                // theta1..theta3 exactly as returned last time
  float l[3];                // the links it was computed with
  float u1x, u1y, u2x, u2y;  // directions of links 1 and 2
  float u3x, u3y;            // direction of link 3: u(psi)
  float l1sq_l2sq, inv_2l1l2;  // arm constants of the two-link solve
  bool valid;
};

// The cache for `cur`, rebuilt (six sin/cos) when it holds another configuration or arm;
// nullptr when the arm is invalid (checked on rebuild only: a hit means the same links, and
// bad limits fail every limit test of the callers, which then take the checked paths).
const TrackGeometry* track_geometry(const ArmModel& arm, const Joints& cur);

// Exact two-link solve with link 3 along (ux, uy) (= u(psi)), the elbow of g; the angles come
// as small increments from g's directions (asin series), so no atan2. theta4 is left to the
// caller. False when out of reach or when a link would turn by more than ~0.2 rad.
struct TrackSolve {
  Joints q;
  float d1x, d1y, d2x, d2y;  // the new directions of links 1 and 2
  float c2;
};
bool track_solve(const ArmModel& arm, const TrackGeometry& g, float wx, float wy, float ux,
                 float uy, float psi, Elbow e, TrackSolve* out);

// Stores a result as the cache's configuration.
void track_store(const TrackSolve& s, float ux, float uy);

}  // namespace detail
}  // namespace kin
}  // namespace redarm
