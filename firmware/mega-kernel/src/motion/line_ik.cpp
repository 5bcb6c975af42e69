// Line steps over the kinematics library's tracking solve, with the kernel's theta4 rule.
#include "motion/line_ik.h"

#include "motion/planner.h"

namespace redarm {
namespace motion {

kin::IkStatus line_step(float x_mm, float y_mm, bool has_phi, float phi_rad,
                        kin::SolutionType type, const kin::Joints& prev, kin::Joints* out) {
  kin::IkRequest req = {x_mm, y_mm, has_phi, phi_rad, kin::type_bit(type)};
  kin::IkResult r = kin::solve_track(kin::default_arm(), req, prev);
  if (r.status != kin::IkStatus::Ok) return r.status;
  *out = r.q;
  if (!has_phi) out->rad[3] = wrist_for_phi(phi_rad, r.q);
  return kin::classify(*out) == type ? kin::IkStatus::Ok : kin::IkStatus::NoSolutionOfType;
}

}  // namespace motion
}  // namespace redarm
