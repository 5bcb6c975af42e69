// The executor's paced segments: a line's segment that would ask a joint for more than its
// speed goes out as pieces a segment apart (executor.cpp sends the rest of a line).
#include <math.h>

#include "motion/executor.h"
#include "motion/joint_lerp.h"

namespace redarm {
namespace motion {

// Near a singular pose a short step of the tool can ask a joint for more than its speed (the
// planner checks the line every 20 mm only): such a segment goes out as n pieces along the
// joints' straight line, dt apart like every segment, n just enough for the limits. Pieces
// closer together, sent with dt's playtime, left the servos behind and then over the limit
// to catch up (a model of them: 395 deg/s against 300); with their own playtime, under
// 5.6 ms, they would be sent as 0 ticks.
void Executor::plan_send(const kin::Joints& from, const kin::Joints& q, float dt_ms,
                         float inv_dt_ms, SendPlan* out) const {
  out->pace_n = 0;
  const float need_ms = lim_ ? fabs_max_delta_time_ms(from, q, *lim_, 1.0f) : 0.0f;
  if (!(need_ms > dt_ms)) return;  // the usual case (and NaN: nothing to pace by)
  out->pace_n = (uint16_t)ceilf(need_ms * inv_dt_ms);
  lerp_joints(from, q, 1.0f / out->pace_n, &out->first);
}

uint32_t Executor::send_segment(const kin::Joints& from, const kin::Joints& q,
                                const SendPlan& plan, float dt_ms, float inv_dt_ms,
                                uint32_t at_us, uint32_t base_us, uint16_t due) {
  pace_n_ = pace_k_ = 0;
  seg_span_ms_ = dt_ms;
  inv_seg_span_ms_ = inv_dt_ms;
  if (plan.pace_n == 0) {
    send(q, dt_ms);
    return 0;
  }
  send(plan.first, dt_ms);
  ++paced_;
  pace_n_ = plan.pace_n;
  pace_from_ = from;
  pace_t0_us_ = at_us;
  seg_span_ms_ = pace_n_ * dt_ms;
  inv_seg_span_ms_ = inv_dt_ms / pace_n_;
  pace_k_ = 1;
  pace_next_ = q;  // seg_next_ is set to q once the segment is sent
  pace_ahead(dt_ms);  // dt_ms: start() sends a prepared line's first before it sets seg_dt_ms_
  // Reached n segments' time from now (a late send had less than dt left of its time).
  const uint32_t reach_us = base_us + (uint32_t)(due * dt_ms * 1000.0f);
  const int32_t late_us = (int32_t)(at_us + (uint32_t)(seg_span_ms_ * 1000.0f) - reach_us);
  return late_us > 0 ? (uint32_t)late_us : 0;
}

// After piece pace_k_ went out: the next one (pace_next_ holds the segment's end, the last
// piece, on entry) and when the one after it falls due, pieces dt_ms apart.
void Executor::pace_ahead(float dt_ms) {
  const uint16_t k = (uint16_t)(pace_k_ + 1);
  if (k < pace_n_) lerp_joints(pace_from_, pace_next_, (float)k / pace_n_, &pace_next_);
  pace_skip_us_ = pace_t0_us_ + (uint32_t)((k + 1) * dt_ms * 1000.0f);
}

// The paced segment's next piece, when due (late: the one due now, skipping those missed).
void Executor::pace_due(uint32_t now_us) {
  if ((int32_t)(now_us - next_due_us_) < 0) return;
  uint16_t k = (uint16_t)(pace_k_ + 1);
  const bool ahead = (int32_t)(now_us - pace_skip_us_) < 0;  // the piece worked out is due
  if (!ahead) {
    while (k < pace_n_ && (int32_t)(now_us - pace_t0_us_) >= (int32_t)(k * seg_dt_ms_ * 1000.0f)) ++k;
  }
  pace_k_ = k;
  if (k == pace_n_) {
    send(seg_next_, seg_dt_ms_);
    next_due_us_ = segment_due_us();
    return;
  }
  if (!ahead) lerp_joints(pace_from_, seg_next_, (float)k / pace_n_, &pace_next_);  // late
  send(pace_next_, seg_dt_ms_);
  next_due_us_ = pace_t0_us_ + (uint32_t)(k * seg_dt_ms_ * 1000.0f);
  pace_next_ = seg_next_;
  pace_ahead(seg_dt_ms_);
}

}  // namespace motion
}  // namespace redarm
