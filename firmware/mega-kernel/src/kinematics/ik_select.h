// The selector's shared state and helpers (internal to kinematics/).
#pragma once

#include "kinematics/ik_boundaries.h"

namespace redarm {
namespace kin {
namespace detail {

struct SelectCtx {
  const ArmModel* arm;
  float wx_mm, wy_mm;  // wrist target
  bool has_phi;
  float phi_rad;
  TypeMask allowed;
  Joints current;  // theta4 already clamped into its limits
  float psi_cur_rad;
};

// Checks the request (InvalidInput in *out when it is bad: q = current, theta4 clamped) and
// fills ctx; false when invalid. check_arm = false skips the arm: for solve_track's cached
// path, whose cache holds only a validated arm (see ik_track_cache.h).
// The answer that moves nothing: the current joints, theta4 clamped into its limits (the arm
// never leaves them), and their type; the status is the caller's.
void hold_current(const ArmModel& arm, const Joints& current, IkResult* out);
bool prepare(const ArmModel& arm, const IkRequest& req, const Joints& current, SelectCtx* ctx,
             IkResult* out, bool check_arm = true);

// Solution at psi with one elbow, theta4 set (phi - psi, or kept); its cost, or -1 when it is
// out of reach, outside a limit, or of a type not in `types`.
float eval_at(const SelectCtx& ctx, float psi_rad, float cos_psi, float sin_psi, Elbow elbow,
              TypeMask types, Joints* q);

// The psi window where theta4 = phi - psi is within its limit: [lo, hi], hi may exceed pi.
// Without phi: the whole circle.
void psi_window(const SelectCtx& ctx, float* lo, float* hi);

// The fast local path; true (and *out filled) only when its result is proved the nearest.
bool select_local(const SelectCtx& ctx, IkResult* out);
// The trig-free path for a target next to the last result (ik_select_track.cpp); same proof.
bool select_track(const SelectCtx& ctx, IkResult* out);
// The global path over the closed-form intervals; always fills out->status.
void select_global(const SelectCtx& ctx, IkResult* out);

}  // namespace detail
}  // namespace kin
}  // namespace redarm
