// Executor stages per block: start (first jog), step (pieces or segments), finish (next block
// starts at the exact end time of this one, so streamed moves do not drift).
#include "motion/executor.h"

#include <math.h>

#include "board/clock.h"
#include "common/float_bits.h"
#include "motion/joint_lerp.h"
#include "motion/line_ik.h"

namespace redarm {
namespace motion {

using proto::Err;

namespace {

float lerp(float a, float b, float f) { return a + (b - a) * f; }

float inverse(float ms) { return ms > 0 ? 1.0f / ms : 0.0f; }  // 0 for no duration

uint16_t segments_of(const Block& b) {  // segments of 11.2 ms or less
  const uint16_t n = (uint16_t)ceilf(b.duration_ms / kSegmentMs);
  return n < 1 ? 1 : n;
}

constexpr uint32_t kPoseEveryUs = 4000;  // a line's pose estimate: 250 Hz is plenty
// Nor in the last 0.5 ms before a jog is due: its float work (~0.2 ms) in the pass the jog
// falls due in sent it that much late (11.2 to 11.3 ms between two S_JOGs).
constexpr int32_t kPoseQuietUs = 500;


float wrap(float a) {
  const float kPi = 3.14159265f;
  while (a > kPi) a -= 2 * kPi;
  while (a <= -kPi) a += 2 * kPi;
  return a;
}

}  // namespace

void Executor::reset(const PlanPose& at) {
  now_ = from_ = to_ = at;
  active_ = false;
  pace_n_ = pace_k_ = 0;
  next_.block = nullptr;
}

void Executor::send(const kin::Joints& q, float ms) { send(q.rad, ms); }

void Executor::send(const float* joint_rad, float ms) {
  if (!sink_) return;
  Err e = sink_->move(joint_rad, ms);
  if (e != Err::Ok && err_ == Err::Ok) {
    err_ = e;
    err_port_ = cur_.port;
  }
}

void Executor::start(const Block& b, uint32_t at_us) {
  // The usual joint move (one jog) goes out first, the bookkeeping after: this is on the path
  // from a G0's newline to its jog.
  // (duration_ms >= 0: compared on the bits, NaN failing as with the float compare)
  const bool one_jog = b.kind == BlockKind::Joint && (b.flags & kBlkJoints) &&
                       float_bits(b.duration_ms) <= float_bits(kMaxPieceMs);
  // A line prepared while the block before it ran (prepare_next): its first segment goes out
  // first too, so that it is not later at the junction than any other segment.
  const bool prepared = next_.block == &b;
  const bool first_out = prepared && next_.st == kin::IkStatus::Ok;
  pace_n_ = pace_k_ = 0;
  uint32_t late_us = 0;  // a paced first segment delays the line by this
  if (one_jog || first_out) {
    cur_.port = b.port;  // for an error of the send
    if (one_jog) send(b.a, b.duration_ms);  // the block's targets as they are: no copy first
    else late_us = send_segment(now_.q, next_.q, next_.plan, next_.seg_dt_ms, next_.inv_seg_dt_ms,
                                at_us, at_us, 1);
  }
  cur_ = b;
  active_ = true;
  start_us_ = at_us;
  next_due_us_ = at_us + (uint32_t)(b.duration_ms * 1000.0f);
  inv_duration_ms_ = prepared ? next_.inv_duration_ms : inverse(b.duration_ms);
  from_ = now_;
  to_ = now_;
  if (b.flags & kBlkZ) to_.z_mm = b.z_mm;
  if (b.flags & kBlkGrip) to_.grip_pct = b.grip_pct;
  if (b.kind == BlockKind::Joint && (b.flags & kBlkJoints)) {
    for (uint8_t j = 0; j < 4; ++j) to_.q.rad[j] = b.a[j];
    piece_ = 1;
    if (one_jog) {  // the usual case: one jog, sent above
      pieces_ = 1;
      piece_ms_ = b.duration_ms;
    } else {
      pieces_ = (uint16_t)ceilf(b.duration_ms / kMaxPieceMs);
      piece_ms_ = b.duration_ms / pieces_;
      kin::Joints first;
      lerp_joints(from_.q, to_.q, 1.0f / pieces_, &first);
      send(first, piece_ms_);
    }
  } else if (b.kind == BlockKind::Line) {
    seg_ = 0;
    ahead_seg_ = 0;
    if (prepared) {
      line_from_ = next_.from;
      segs_ = next_.segs;
      seg_dt_ms_ = next_.seg_dt_ms;
      inv_seg_dt_ms_ = next_.inv_seg_dt_ms;
      ahead_seg_ = 1;
      ahead_st_ = next_.st;
      ahead_q_ = next_.q;
      ahead_plan_ = next_.plan;
    } else {
      line_from_ = kin::forward(kin::default_arm(), from_.q);
      segs_ = segments_of(b);
      seg_dt_ms_ = b.duration_ms / segs_;
      inv_seg_dt_ms_ = inverse(seg_dt_ms_);
    }
    pose_us_ = 0;
    ahead_skip_us_ = at_us + (uint32_t)(seg_dt_ms_ * 1000.0f);  // segment 2's time
    seg_prev_ = seg_next_ = from_.q;
    seg_count_ = 0;
    seg_first_us_ = at_us;
    if (first_out) {  // sent above
      seg_ = 1;
      start_us_ += late_us;
      segment_sent(next_.q, at_us);
    } else {
      seg_span_ms_ = seg_dt_ms_;
      inv_seg_span_ms_ = inv_seg_dt_ms_;
      next_due_us_ = at_us;  // its first segment: now (the pose's 4 ms timer held it back)
    }
  }
  next_.block = nullptr;  // used, or for another block
}

void Executor::prepare_next(const Queue& q) {
  const Block* n = q.second();
  if (!n || n->kind != BlockKind::Line || next_.block == n) return;
  next_.from = kin::forward(kin::default_arm(), to_.q);
  next_.segs = segments_of(*n);
  next_.seg_dt_ms = n->duration_ms / next_.segs;
  next_.inv_seg_dt_ms = inverse(next_.seg_dt_ms);
  next_.inv_duration_ms = inverse(n->duration_ms);
  next_.st = segment_ik(*n, next_.from, next_.segs, 1, to_.q, &next_.q);
  if (next_.st == kin::IkStatus::Ok)
    plan_send(to_.q, next_.q, next_.seg_dt_ms, next_.inv_seg_dt_ms, &next_.plan);
  // Not worked out (within a planner's IK): again on a later pass.
  next_.block = next_.st == kin::IkStatus::Aborted ? nullptr : n;
}

// Joint block: position estimate is linear in time (the servo's own profile is close to it).
bool Executor::step_joint(uint32_t t_us) {
  float t_ms = t_us * 0.001f;
  float f = cur_.duration_ms > 0 ? t_ms * inv_duration_ms_ : 1.0f;
  if (f > 1.0f) f = 1.0f;
  if ((cur_.flags & kBlkJoints) && piece_ < pieces_ && t_ms >= piece_ * piece_ms_) {
    ++piece_;
    kin::Joints next;
    lerp_joints(from_.q, to_.q, (float)piece_ / pieces_, &next);
    send(next, piece_ms_);
  }
  lerp_joints(from_.q, to_.q, f, &now_.q);
  now_.z_mm = lerp(from_.z_mm, to_.z_mm, f);
  now_.grip_pct = lerp(from_.grip_pct, to_.grip_pct, f);
  return f >= 1.0f;
}

kin::IkStatus Executor::segment_ik(const Block& b, const kin::Pose& from, uint16_t segs,
                                   uint16_t k, const kin::Joints& prev, kin::Joints* out) {
  float s = (float)k / segs;
  bool has_phi = (b.flags & kBlkHasPhi) != 0;
  float phi = has_phi ? from.phi_rad + wrap(b.a[2] - from.phi_rad) * s : from.phi_rad;
  uint32_t t_ik = board::micros_now();
  // A step that jumps to another configuration stops the line there (error 27).
  kin::IkStatus st = line_step(lerp(from.x_mm, b.a[0], s), lerp(from.y_mm, b.a[1], s), has_phi,
                               wrap(phi), (kin::SolutionType)b.type, prev, out, kLineJumpRad,
                               !within_ik_);
  t_ik = board::micros_now() - t_ik;
  if (t_ik > ik_max_us_) ik_max_us_ = t_ik;
  // Needed the search within a planner's IK: no more tries (each ~1.3 ms) until it ends
  if (st == kin::IkStatus::Aborted) deferred_ = true;
  return st;
}

// Segment seg_ (its joints q) went out at at_us: the next one is due at seg_ * dt, and its
// IK is worked out now, so that only its jog is left for then.
void Executor::segment_sent(const kin::Joints& q, uint32_t at_us) {
  seg_prev_ = seg_next_;
  seg_next_ = q;
  ++seg_count_;
  seg_last_us_ = at_us;
  if (seg_ == segs_) to_.q = seg_next_;
  ahead_seg_ = 0;
  next_due_us_ = segment_due_us();
  if (seg_ < segs_) {
    ahead_st_ = segment_ik(cur_, line_from_, segs_, (uint16_t)(seg_ + 1), seg_next_, &ahead_q_);
    if (ahead_st_ == kin::IkStatus::Ok)
      plan_send(seg_next_, ahead_q_, seg_dt_ms_, inv_seg_dt_ms_, &ahead_plan_);
    // Not worked out (within a planner's IK): when it falls due.
    if (ahead_st_ != kin::IkStatus::Aborted) ahead_seg_ = (uint16_t)(seg_ + 1);
  }
  ahead_skip_us_ = start_us_ + (uint32_t)((seg_ + 1) * seg_dt_ms_ * 1000.0f);
  if (pacing()) next_due_us_ = pace_t0_us_ + (uint32_t)(pace_k_ * seg_dt_ms_ * 1000.0f);
}

uint32_t Executor::segment_due_us() const {
  const float ms = seg_ < segs_ ? seg_ * seg_dt_ms_ : cur_.duration_ms;
  return start_us_ + (uint32_t)(ms * 1000.0f);
}

// Line block: segment k is sent at (k-1) * dt and reached at k * dt, with IK at its point.
bool Executor::step_line(uint32_t t_us) {
  const float dt_ms = seg_dt_ms_;
  const uint32_t now_us = start_us_ + t_us;
  // One segment per pass at most: when late (a slow IK, a long reply), jump to the segment
  // due now rather than sending every missed one, which would only make us later still.
  if (pacing()) {
    pace_due(now_us);
  } else if (seg_ < segs_) {
    uint16_t due = 0;
    if (ahead_seg_ == seg_ + 1 && (int32_t)(now_us - next_due_us_) >= 0 &&
        (int32_t)(now_us - ahead_skip_us_) < 0) {
      // The usual case, in integers: the segment worked out ahead is due, and not yet the
      // one after it. Its jog goes out at once (the float work below took ~0.1 ms).
      due = ahead_seg_;
    } else {
      // Signed: a paced segment at a line's start moves its block time back past now.
      const float t_ms = (float)(int32_t)t_us * 0.001f;
      if (t_ms >= seg_ * dt_ms) {
        due = (uint16_t)((uint16_t)(t_ms * inv_seg_dt_ms_) + 1);
        // At least the next: just past its time, the reciprocal's rounding can floor t / dt
        // to the segment before, which went out already (its IK again, then a duplicate jog).
        if (due <= seg_) due = (uint16_t)(seg_ + 1);
        if (due > segs_) due = segs_;
      }
    }
    if (due) {
      kin::Joints q;
      kin::IkStatus st;
      SendPlan plan;
      const bool ahead = ahead_seg_ == due;
      if (ahead) {
        q = ahead_q_;
        st = ahead_st_;
      } else {
        st = segment_ik(cur_, line_from_, segs_, due, seg_next_, &q);
      }
      if (st == kin::IkStatus::Aborted) return false;  // within a planner's IK: after it
      seg_ = due;
      if (st != kin::IkStatus::Ok) {  // this segment is never sent: motion stops here
        err_ = ik_error(st);
        err_port_ = cur_.port;
        return true;
      }
      if (!ahead) plan_send(seg_next_, q, dt_ms, inv_seg_dt_ms_, &plan);
      const uint32_t late_us = send_segment(seg_next_, q, ahead ? ahead_plan_ : plan, dt_ms,
                                            inv_seg_dt_ms_, now_us, start_us_, due);
      if (late_us) {  // the rest of the line later by as much: block time moves back
        start_us_ += late_us;
        t_us -= late_us;
      }
      segment_sent(q, now_us);
    }
  }
  const float t_ms = (float)(int32_t)t_us * 0.001f;
  float f = cur_.duration_ms > 0 ? t_ms * inv_duration_ms_ : 1.0f;
  if (f > 1.0f) f = 1.0f;
  if (f < 0.0f) f = 0.0f;
  const bool done = f >= 1.0f && seg_ == segs_ && !pacing();
  // The pose estimate (status, M114, the FT90M pulses) every few ms, not every pass: its
  // float work (~0.15 ms) lengthened every pass, and so the jitter of each segment's send.
  // None when done: the caller sets the pose to the line's end, and starts the next block.
  if (!done && t_us - pose_us_ >= kPoseEveryUs &&
      (int32_t)(next_due_us_ - now_us) >= kPoseQuietUs) {
    pose_us_ = t_us;
    float f_seg = dt_ms > 0 ? (t_ms - seg_ * dt_ms + seg_span_ms_) * inv_seg_span_ms_ : 1.0f;
    if (f_seg > 1.0f) f_seg = 1.0f;
    if (f_seg < 0.0f) f_seg = 0.0f;
    lerp_joints(seg_prev_, seg_next_, f_seg, &now_.q);
    now_.z_mm = lerp(from_.z_mm, to_.z_mm, f);
    now_.grip_pct = lerp(from_.grip_pct, to_.grip_pct, f);
  }
  return done;
}

void Executor::update(uint32_t now_us, Queue* q) {
  if (!within_ik_) deferred_ = false;
  for (uint8_t guard = 0; guard < 4; ++guard) {
    if (!active_) {
      const Block* b = q->front();
      if (!b) return;
      start(*b, now_us);
    }
    uint32_t t_us = now_us - start_us_;
    // Between a line's segments nothing is due but the pose estimate (every 4 ms): an integer
    // test skips step_line's float work on most passes. Shorter passes send a segment that
    // falls due in the middle of one sooner (the gaps between S_JOGs ranged 10.8 to 11.3 ms).
    if (cur_.kind == BlockKind::Line && seg_ < segs_) {
      const int32_t until_us = (int32_t)(next_due_us_ - now_us);
      if (until_us > 0 && (t_us - pose_us_ < kPoseEveryUs || until_us < kPoseQuietUs)) return;
    }
    bool done;
    switch (cur_.kind) {
      case BlockKind::Line: done = step_line(t_us); break;
      case BlockKind::Dwell: done = t_us >= (uint32_t)(cur_.duration_ms * 1000.0f); break;
      default: done = step_joint(t_us); break;
    }
    if (err_ != Err::Ok) {
      fail(err_, q);
      return;
    }
    if (!done) {
      // The end pose is known once a line's last segment is out, or a joint move's target.
      if (cur_.kind != BlockKind::Line || seg_ == segs_) prepare_next(*q);
      return;
    }
    now_ = to_;
    active_ = false;
    ++blocks_done_;
    uint32_t end_us = start_us_ + (uint32_t)(cur_.duration_ms * 1000.0f);
    q->pop();
    const Block* next = q->front();
    if (!next) return;
    // Back to back: the next block starts when this one ended (unless we are late by more
    // than a segment, then from now).
    start(*next, (now_us - end_us) < 11200u ? end_us : now_us);
  }
}

void Executor::update_within_ik(uint32_t now_us, Queue* q) {
  if (deferred_) return;  // its held-psi solve (~1.3 ms) failed once: not at every poll
  within_ik_ = true;
  update(now_us, q);
  within_ik_ = false;
}

void Executor::fail(Err e, Queue* q) {
  if (sink_) sink_->stop();
  pace_n_ = pace_k_ = 0;
  q->clear();
  next_.block = nullptr;
  active_ = false;
  to_ = now_;
  err_ = e;
}

void Executor::stop(Queue* q) {
  if (sink_) sink_->stop();
  pace_n_ = pace_k_ = 0;
  q->clear();
  next_.block = nullptr;
  active_ = false;
  to_ = from_ = now_;
}

bool Executor::jog_due_within(uint32_t now_us, int32_t window_us) const {
  if (!active_) return false;
  const int32_t until_us = (int32_t)(next_due_us_ - now_us);
  return until_us > -kLongOverdueUs && until_us < window_us;
}

bool Executor::take_error(Err* e, uint8_t* port) {
  if (err_ == Err::Ok || active_) return false;
  *e = err_;
  *port = err_port_;
  err_ = Err::Ok;
  return true;
}

float Executor::segment_rate_hz() const {
  if (seg_count_ < 2 || seg_last_us_ == seg_first_us_) return 0;
  return (seg_count_ - 1) * 1.0e6f / (float)(seg_last_us_ - seg_first_us_);
}

}  // namespace motion
}  // namespace redarm
