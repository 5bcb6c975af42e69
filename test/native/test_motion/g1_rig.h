// The motion tests' rig: a G1 through the real planner and executor on the fake board.
#pragma once

#include <string.h>

#include "board/clock.h"
#include "board/native/fake_board.h"
#include "kinematics/kinematics.h"
#include "motion/executor.h"
#include "motion/planner.h"
#include "motion/queue.h"

namespace g1rig {

using namespace redarm;

inline motion::SpeedLimits joint_limits(float deg_s) {
  motion::SpeedLimits lim;
  memset(&lim, 0, sizeof(lim));
  for (int j = 0; j < 4; ++j) lim.joint_deg_s[j] = deg_s;
  lim.z_mm_s = 50;
  lim.grip_pct_s = 200;
  motion::fill_joint_rates(&lim);
  return lim;
}

struct Result {
  proto::Err planned;     // plan_move's answer
  proto::Err stopped;     // the executor's runtime error (Ok: it ran to its end)
  bool queue_empty;       // right after planning
  kin::Joints planned_q;  // the planner's pose after planning
  float planned_ms;       // the block's duration (0 when refused)
  uint32_t paced;         // segments the executor paced
};

// G1 from joints q0 to (x, y) at feed mm/min (policy any) on a fresh clock, planned and,
// when accepted, run to its end (passes 50 us apart), its jogs sent to sink; with pace the
// executor keeps lim's joint speeds.
inline Result run_g1(const kin::Joints& q0, float x_mm, float y_mm, float feed,
                     const motion::SpeedLimits& lim, bool pace, motion::JointSink* sink) {
  fake::reset_all();
  motion::PlanPose at;
  memset(&at, 0, sizeof(at));
  at.q = q0;
  motion::Planner planner;
  planner.reset(at);
  motion::Queue queue;
  motion::Executor ex;
  ex.set_sink(sink);
  if (pace) ex.set_limits(&lim);
  ex.reset(at);
  motion::MoveRequest m;
  memset(&m, 0, sizeof(m));
  m.linear = true;
  m.has = motion::kHasX | motion::kHasY;
  m.x_mm = x_mm;
  m.y_mm = y_mm;
  m.feed_per_min = feed;
  m.speed_factor = 1;
  m.type_override = motion::kNoOverride;
  Result r = {planner.plan_move(m, motion::kPolicyAny, lim, false, &queue), proto::Err::Ok,
              queue.empty(), planner.pose().q, 0, 0};
  if (!queue.empty()) r.planned_ms = queue.front()->duration_ms;
  for (int k = 0; k < 400000 && (ex.active() || !queue.empty()); ++k) {
    ex.update(board::micros_now(), &queue);
    fake::advance_us(50);
  }
  uint8_t port;
  ex.take_error(&r.stopped, &port);
  r.paced = ex.segments_paced();
  return r;
}

}  // namespace g1rig
