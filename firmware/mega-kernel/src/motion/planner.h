// The planner: validates a move against the arm (limits, IK, solution type policy, speeds),
// computes its duration and queues it. It keeps the pose at the end of the queue.
#pragma once

#include <stdint.h>

#include "kinematics/kinematics.h"
#include "motion/queue.h"
#include "protocol/command_table.h"

namespace redarm {
namespace motion {

// Type policy for Cartesian targets (values match proto::TypeWord).
enum TypePolicy : uint8_t { kPolicyRR = 0, kPolicyRL, kPolicyLR, kPolicyLL, kPolicyAny,
                            kPolicyKeep };
constexpr uint8_t kNoOverride = 0xFF;
// |R| beyond ten turns is refused (error 10): a float of 1e4 degrees still resolves 0.001
// degree, and no pose needs more turns.
constexpr float kMaxAbsRDeg = 3600.0f;

enum MoveHas : uint16_t {
  kHasX = 0x001, kHasY = 0x002, kHasR = 0x004, kHasZ = 0x008, kHasGrip = 0x010,
  kHasA = 0x020, kHasB = 0x040, kHasC = 0x080, kHasD = 0x100,
};
constexpr uint16_t kHasCartesian = kHasX | kHasY | kHasR;
constexpr uint16_t kHasJoints = kHasA | kHasB | kHasC | kHasD;

struct MoveRequest {
  bool linear;           // G1
  uint16_t has;          // MoveHas bits; absolute values (relative mode resolved before)
  float x_mm, y_mm, r_deg, z_mm, grip_pct;
  float joint_deg[4];
  float feed_per_min;    // G1: mm/min (Cartesian) or deg/min (joints)
  float speed_factor;    // 0..1 (M220)
  uint8_t type_override; // TypePolicy or kNoOverride
  uint8_t port;
};

struct PlanPose {
  kin::Joints q;
  float z_mm;
  float grip_pct;
};

// Joints, Z and gripper durations use these (from settings): deg/s and mm/s.
struct SpeedLimits {
  float joint_deg_s[4];
  float joint_ms_per_rad[4];  // 1000 / rad_s, 0 when unlimited: fill_joint_rates() sets it
  bool joint_rates_equal;     // all four the same (the default): one multiplication per move
  float z_mm_s;
  float grip_pct_s;
};
// joint_ms_per_rad from joint_deg_s (four divisions: callers cache the result).
void fill_joint_rates(SpeedLimits* lim);
// The slowest joint's time from a to b (ms) within lim, divided by the speed factor.
float fabs_max_delta_time_ms(const kin::Joints& a, const kin::Joints& b, const SpeedLimits& lim,
                             float factor);

class Planner {
 public:
  void reset(const PlanPose& at);  // after a stop, boot, or leaving check mode
  const PlanPose& pose() const { return pose_; }
  // FK of the planned joints (about 0.9 ms on the AVR), kept until the planned pose changes:
  // a line's start, which M2412 works out on a pass of its own before the line's checks.
  kin::Pose tool() const;
  kin::SolutionType type() const { return pose_type(); }
  // The planned pose's phi (the sum of the joints) and solution type, which a Cartesian move
  // needs before its IK: worked out here in the loop's idle time after a move's jog has gone
  // out (~500 cycles on the AVR off the next G0's path), else on demand. Cheap when done.
  void prepare() const {
    if (!derived_ok_) derive();
  }

  // Validates, then queues (or only updates the planned pose when check_only). On an error
  // nothing is queued and the planned pose is unchanged.
  proto::Err plan_move(const MoveRequest& m, uint8_t policy, const SpeedLimits& lim,
                       bool check_only, Queue* q);
  proto::Err plan_dwell(float ms, uint8_t port, bool check_only, Queue* q);

  // The solution a Cartesian G0 would take from the planned pose (M2301 and G0).
  proto::Err solve_target(float x_mm, float y_mm, bool has_phi, float phi_rad, uint8_t policy,
                          kin::Joints* out) const;

 private:
  proto::Err plan_line(const MoveRequest& m, uint8_t policy, const SpeedLimits& lim,
                       const kin::Pose& end, bool has_phi, PlanPose* target, float* dur_ms,
                       uint8_t* line_type) const;
  void derive() const;
  float pose_phi() const {
    prepare();
    return phi_rad_;
  }
  kin::SolutionType pose_type() const {
    prepare();
    return type_;
  }
  PlanPose pose_;
  mutable bool derived_ok_ = false;  // phi_rad_ and type_ are those of pose_
  mutable float phi_rad_ = 0;
  mutable kin::SolutionType type_ = kin::SolutionType::RR;
  mutable bool tool_ok_ = false;  // tool_ is FK of pose_.q
  mutable kin::Pose tool_ = {0, 0, 0, 0};
};

proto::Err ik_error(kin::IkStatus s);
float deg_to_rad(float deg);
float rad_to_deg(float rad);
// theta4 for orientation phi, given the other three joints, clamped into its limits.
float wrist_for_phi(float phi_rad, const kin::Joints& q);

}  // namespace motion
}  // namespace redarm
