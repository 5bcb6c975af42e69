// Planning stages: resolve the target (IK with the type policy), validate, time, queue.
#include "motion/planner.h"

#include <math.h>

#include "board/system.h"
#include "common/float_bits.h"
#include "motion/ft90m.h"
#include "motion/line_check.h"
#include "motion/line_ik.h"

namespace redarm {
namespace motion {

using proto::Err;

namespace {

constexpr float kPi = 3.14159265f;
constexpr float kMinMoveMs = 11.2f;     // one servo control period
// The longest move: a slower one (an F far too low for its length) is refused on its line.
// The executor counts a line's segments in 16 bits (54,545 of 11 ms here) and its times in
// 32-bit microseconds; past them a move accepted with ok failed mid-way (error 10, stop).
constexpr float kMaxMoveMs = 600000.0f;  // 10 minutes
// A line's duration (the joints' speed limits) from its IK every 20 mm, at most 4 points, in
// floats as the executor solves it: its path is checked point by point before (line_check.h);
// between these points a segment that turns a joint too fast is paced by the executor.
constexpr float kLineCheckStepMm = 20.0f;
constexpr uint8_t kLineChecksMax = 4;
constexpr float kDefaultFeedMmMin = 3000.0f;

// How long `amount` (mm, or deg for a joint-space G1) takes at the move's F (the default
// when none was ever given), scaled by M220.
float ms_at_feed(float amount, const MoveRequest& m, float factor) {
  const float feed = m.feed_per_min > 0 ? m.feed_per_min : kDefaultFeedMmMin;
  return amount / (feed / 60.0f * factor) * 1000.0f;
}

float wrap_pi(float a) {
  // Already in (-pi, pi] (the usual case, NaN never): two integer compares on order keys
  // (see float_bits.h) instead of two float ones.
  const int32_t k = float_order(a);
  if (k <= float_order(kPi) && k > float_order(-kPi)) return a;
  // Not a loop of 2 pi steps: R9999999 took 28,000 of them (0.4 s, the jogs held up) and an
  // infinite R never ended (the watchdog reset the Mega). NaN for inf, which the IK refuses.
  return kin::wrap_angle(a);
}

// The default arm's joint limits as order keys, worked out once: computed in the loop below
// they were ~70 cycles of every move's limit test.
struct LimitKeys {
  int32_t lo[4], hi[4];
};
LimitKeys make_limit_keys() {
  const kin::ArmModel& arm = kin::default_arm();
  LimitKeys k;
  for (uint8_t j = 0; j < 4; ++j) {
    k.lo[j] = float_order(arm.min_rad[j]);
    k.hi[j] = float_order(arm.max_rad[j]);
  }
  return k;
}
// At start-up (the arm is a constant, initialised before any constructor runs): no guard
// test on every use.
const LimitKeys kLimitKeys = make_limit_keys();

// kin::within_limits(default_arm(), q) on the floats' order keys (eight float compares are
// ~600 cycles on the AVR, on the path from a G0's newline to its jog); the same answer for
// every input, NaN included.
bool joints_within_limits(const kin::Joints& q) {
  const LimitKeys& k = kLimitKeys;
  for (uint8_t j = 0; j < 4; ++j) {
    const int32_t v = float_order(q.rad[j]);
    if (v < k.lo[j] || v > k.hi[j]) return false;
  }
  return true;
}

kin::TypeMask allowed_for(uint8_t policy, kin::SolutionType current) {
  if (policy <= kPolicyLL) return kin::type_bit((kin::SolutionType)policy);
  if (policy == kPolicyAny) return kin::kAllTypes;
  return kin::type_bit(current);
}

// (f > 0.01f && f <= 1.0f) ? f : 1.0f, on the bits: negatives and NaN fail as they do there.
float clamp_factor(float f) {
  const uint32_t b = float_bits(f);
  return (b > float_bits(0.01f) && b <= float_bits(1.0f)) ? f : 1.0f;
}

}  // namespace

// The slowest joint's time from precomputed ms per radian: one multiplication per joint, and
// a division only under a speed factor (float division is ~500 cycles on the AVR, and this is
// on the G0 latency path). The maxima are taken on the bits (the values are >= 0).
float fabs_max_delta_time_ms(const kin::Joints& a, const kin::Joints& b, const SpeedLimits& lim,
                             float factor) {
  float worst = 0;
  uint32_t worst_bits = 0;
  if (lim.joint_rates_equal) {
    for (uint8_t j = 0; j < 4; ++j) {
      const float d = fabsf(b.rad[j] - a.rad[j]);
      const uint32_t bits = float_bits(d);
      if (nonneg_greater(bits, worst_bits)) {
        worst = d;
        worst_bits = bits;
      }
    }
    worst *= lim.joint_ms_per_rad[0];
  } else {
    for (uint8_t j = 0; j < 4; ++j) {
      const float t = fabsf(b.rad[j] - a.rad[j]) * lim.joint_ms_per_rad[j];
      const uint32_t bits = float_bits(t);
      if (nonneg_greater(bits, worst_bits)) {
        worst = t;
        worst_bits = bits;
      }
    }
  }
  return float_bits(factor) == float_bits(1.0f) ? worst : worst / factor;
}

void fill_joint_rates(SpeedLimits* lim) {
  for (uint8_t j = 0; j < 4; ++j) {
    const float v = lim->joint_deg_s[j];
    lim->joint_ms_per_rad[j] = v > 0 ? rad_to_deg(1000.0f) / v : 0.0f;  // ms/s x deg/rad / deg/s
  }
  const float* r = lim->joint_ms_per_rad;
  lim->joint_rates_equal = r[0] == r[1] && r[0] == r[2] && r[0] == r[3];
}

float deg_to_rad(float deg) { return deg * (kPi / 180.0f); }
float rad_to_deg(float rad) { return rad * (180.0f / kPi); }

float wrist_for_phi(float phi_rad, const kin::Joints& q) {
  const kin::ArmModel& arm = kin::default_arm();
  float t4 = wrap_pi(phi_rad - q.rad[0] - q.rad[1] - q.rad[2]);
  // (The limits' keys fold into constants here: the arm is a constant and the joint fixed.)
  if (float_order(t4) < float_order(arm.min_rad[3])) t4 = arm.min_rad[3];
  if (float_order(t4) > float_order(arm.max_rad[3])) t4 = arm.max_rad[3];
  return t4;
}

Err ik_error(kin::IkStatus s) {
  switch (s) {
    case kin::IkStatus::Ok: return Err::Ok;
    case kin::IkStatus::InvalidInput: return Err::bad_value;
    case kin::IkStatus::Unreachable: return Err::unreachable;
    case kin::IkStatus::OutOfLimits: return Err::joint_limits;
    case kin::IkStatus::NoSolutionOfType: return Err::wrong_type;
    case kin::IkStatus::Aborted: return Err::aborted;
    case kin::IkStatus::Discontinuous: return Err::configuration_jump;
    default: return Err::orientation;
  }
}

void Planner::reset(const PlanPose& at) {
  pose_ = at;
  derived_ok_ = false;
  tool_ok_ = false;
}

void Planner::derive() const {
  phi_rad_ = pose_.q.rad[0] + pose_.q.rad[1] + pose_.q.rad[2] + pose_.q.rad[3];
  type_ = kin::classify(pose_.q);
  derived_ok_ = true;
}

kin::Pose Planner::tool() const {
  if (!tool_ok_) {
    tool_ = kin::forward(kin::default_arm(), pose_.q);
    tool_ok_ = true;
  }
  return tool_;
}

Err Planner::solve_target(float x_mm, float y_mm, bool has_phi, float phi_rad, uint8_t policy,
                          kin::Joints* out) const {
  const kin::ArmModel& arm = kin::default_arm();
  kin::SolutionType cur = type();
  kin::IkRequest req = {x_mm, y_mm, has_phi, wrap_pi(phi_rad), allowed_for(policy, cur)};
  // Any type, the current one first (kept whenever it is feasible at all).
  const kin::TypeMask prefer = policy == kPolicyAny ? kin::type_bit(cur) : 0;
  kin::IkResult r = kin::solve_nearest_fast(arm, req, pose_.q, prefer);
  if (r.status != kin::IkStatus::Ok) return ik_error(r.status);
  *out = r.q;
  if (!has_phi) out->rad[3] = wrist_for_phi(phi_rad, r.q);
  return joints_within_limits(*out) ? Err::Ok : Err::joint_limits;
}

Err Planner::plan_line(const MoveRequest& m, uint8_t policy, const SpeedLimits& lim,
                       const kin::Pose& end, bool has_phi, PlanPose* target, float* dur_ms,
                       uint8_t* line_type) const {
  kin::Pose start = tool();
  kin::SolutionType cur = type();
  if (policy <= kPolicyLL && policy != (uint8_t)cur) return Err::wrong_type;
  float dx = end.x_mm - start.x_mm, dy = end.y_mm - start.y_mm;
  float len = sqrtf(dx * dx + dy * dy);
  uint8_t n = (uint8_t)ceilf(len / kLineCheckStepMm);
  if (n < 1) n = 1;
  if (n > kLineChecksMax) n = kLineChecksMax;
  float dphi = wrap_pi(end.phi_rad - start.phi_rad);
  float factor = clamp_factor(m.speed_factor);
  kin::Joints prev = pose_.q;
  float worst_ms = 0;
  for (uint8_t k = 1; k <= n; ++k) {
    // Its float IK has no polls of its own: a jog due meanwhile goes out from here (a stop too).
    if (kin::ik_abort_requested()) return Err::aborted;
    float s = (float)k / n;
    // The same steps as the executor's (held psi, else the nearest of the type), coarser.
    kin::Joints q;
    kin::IkStatus st = line_step(start.x_mm + dx * s, start.y_mm + dy * s, has_phi,
                                 has_phi ? wrap_pi(start.phi_rad + dphi * s) : start.phi_rad,
                                 cur, prev, &q);
    if (st != kin::IkStatus::Ok) return ik_error(st);
    float t = fabs_max_delta_time_ms(prev, q, lim, factor);
    if (t > worst_ms) worst_ms = t;
    prev = q;
    board::watchdog_kick();  // each IK is bounded; several in a row may not be
  }
  // Then the path point by point: a line that cannot be followed to its end is refused
  // before it starts, at its first point that fails (about 6 % of random lines were stopped
  // mid-way between the points above).
  Err path = check_line_path(start, end, has_phi, cur, pose_.q);
  if (path != Err::Ok) return path;
  // F is the tool's speed along its path, the Z stage's travel included (as in G-code).
  const float dz = (m.has & kHasZ) ? m.z_mm - pose_.z_mm : 0.0f;
  const float path_mm = dz == 0.0f ? len : sqrtf(len * len + dz * dz);
  float tool_ms = ms_at_feed(path_mm, m, factor);
  float joint_ms = worst_ms * n;
  target->q = prev;
  *dur_ms = tool_ms > joint_ms ? tool_ms : joint_ms;
  *line_type = (uint8_t)cur;
  return Err::Ok;
}

Err Planner::plan_move(const MoveRequest& m, uint8_t policy, const SpeedLimits& lim,
                       bool check_only, Queue* q) {
  if ((m.has & kHasCartesian) && (m.has & kHasJoints)) return Err::mixed_coordinates;
  if ((m.has & kHasR) && !(fabsf(m.r_deg) <= kMaxAbsRDeg)) return Err::bad_value;
  if (m.type_override != kNoOverride) policy = m.type_override;
  float factor = clamp_factor(m.speed_factor);
  PlanPose target = pose_;
  // Built in place in the queue's next slot (committed only once it is valid): no 32-byte
  // zeroing and no copy into the ring on the path from a G0's newline to its jog.
  Block local;
  Block* slot = check_only ? nullptr : q->next_slot();
  Block& b = slot ? *slot : local;
  b.kind = BlockKind::Joint;
  b.flags = 0;
  b.type = 0;
  b.port = m.port;
  b.a[3] = 0;  // unused by lines
  float dur = 0;
  // A type word with no coordinate ("G0 TLL") is a Cartesian move to the present point, the
  // words left out keeping their value: it answered ok and changed nothing before.
  const bool cartesian = (m.has & kHasCartesian) ||
                         (m.type_override != kNoOverride && !(m.has & kHasJoints));
  if (cartesian) {
    // FK (about 0.9 ms on the AVR) only when a word is left out or for a line's start; phi
    // is the sum of the joints either way.
    kin::Pose cur = {0, 0, 0, pose_phi()};
    if (m.linear || (m.has & (kHasX | kHasY)) != (kHasX | kHasY)) cur = tool();
    kin::Pose end = {(m.has & kHasX) ? m.x_mm : cur.x_mm, (m.has & kHasY) ? m.y_mm : cur.y_mm,
                     cur.z_mm, (m.has & kHasR) ? deg_to_rad(m.r_deg) : cur.phi_rad};
    bool has_phi = (m.has & kHasR) != 0;
    if (m.linear) {
      Err e = plan_line(m, policy, lim, end, has_phi, &target, &dur, &b.type);
      if (e != Err::Ok) return e;
      b.kind = BlockKind::Line;
      b.a[0] = end.x_mm;
      b.a[1] = end.y_mm;
      b.a[2] = end.phi_rad;
      if (has_phi) b.flags |= kBlkHasPhi;
    } else {
      Err e = solve_target(end.x_mm, end.y_mm, has_phi, end.phi_rad, policy, &target.q);
      if (e != Err::Ok) return e;
    }
  } else {
    for (uint8_t j = 0; j < 4; ++j) {
      if (m.has & (kHasA << j)) target.q.rad[j] = deg_to_rad(m.joint_deg[j]);
    }
    if (!joints_within_limits(target.q)) return Err::joint_limits;
  }
  if (m.has & kHasZ) {
    if (!z_in_range(m.z_mm)) return Err::bad_value;
    target.z_mm = m.z_mm;
    b.flags |= kBlkZ;
  }
  if (m.has & kHasGrip) {
    if (!(m.grip_pct >= 0.0f && m.grip_pct <= 100.0f)) return Err::bad_value;
    target.grip_pct = m.grip_pct;
    b.flags |= kBlkGrip;
  }
  if (b.kind == BlockKind::Joint) {
    dur = fabs_max_delta_time_ms(pose_.q, target.q, lim, factor);
    if (m.linear && (m.has & kHasJoints)) {
      float lead_deg = 0;
      for (uint8_t j = 0; j < 4; ++j) {
        float d = fabsf(rad_to_deg(target.q.rad[j] - pose_.q.rad[j]));
        if (d > lead_deg) lead_deg = d;
      }
      float lead_ms = ms_at_feed(lead_deg, m, factor);
      if (lead_ms > dur) dur = lead_ms;
    } else if (m.linear && (b.flags & kBlkZ)) {
      // G1 Z alone: the stage at F mm/min (it went at the M203 Z speed whatever F said),
      // within that speed (below).
      float feed_ms = ms_at_feed(fabsf(target.z_mm - pose_.z_mm), m, factor);
      if (feed_ms > dur) dur = feed_ms;
    }
    for (uint8_t j = 0; j < 4; ++j) b.a[j] = target.q.rad[j];
    if (cartesian || (m.has & kHasJoints)) b.flags |= kBlkJoints;
  }
  if (b.flags & kBlkZ) {
    float t = fabsf(target.z_mm - pose_.z_mm) / (lim.z_mm_s * factor) * 1000.0f;
    if (t > dur) dur = t;
  }
  if (b.flags & kBlkGrip) {
    float t = fabsf(target.grip_pct - pose_.grip_pct) / (lim.grip_pct_s * factor) * 1000.0f;
    if (t > dur) dur = t;
  }
  if (!(b.flags & (kBlkJoints | kBlkZ | kBlkGrip)) && b.kind == BlockKind::Joint) {
    return Err::Ok;  // nothing to move (e.g. "G0 F3000"): only modal state changed
  }
  // dur >= 0: compared on the bits (NaN stays NaN, as with the float compare; it is refused)
  if (!(float_bits(dur) <= float_bits(kMaxMoveMs))) return Err::bad_value;
  b.duration_ms = float_bits(dur) < float_bits(kMinMoveMs) ? kMinMoveMs : dur;
  b.z_mm = target.z_mm;
  b.grip_pct = target.grip_pct;
  if (!check_only) {
    if (!slot) return Err::busy;  // the queue is full
    q->commit_slot();
  }
  pose_ = target;
  derived_ok_ = false;
  tool_ok_ = false;
  return Err::Ok;
}

Err Planner::plan_dwell(float ms, uint8_t port, bool check_only, Queue* q) {
  if (!(ms >= 0.0f && ms <= 3600000.0f)) return Err::bad_value;
  if (check_only) return Err::Ok;
  Block b = {};
  b.kind = BlockKind::Dwell;
  b.port = port;
  b.duration_ms = ms;
  b.z_mm = pose_.z_mm;
  b.grip_pct = pose_.grip_pct;
  return q->push(b) ? Err::Ok : Err::busy;
}

}  // namespace motion
}  // namespace redarm
