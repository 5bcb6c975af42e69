// The executor: runs the queue in real time. Joint moves go out as one synchronised S_JOG
// (split into pieces of at most 2844.8 ms, the servo's longest playtime); lines are cut into
// segments of at most 11 ms with IK at each, one segment ahead; Z and gripper alongside.
#pragma once

#include <stdint.h>

#include "motion/planner.h"
#include "motion/queue.h"
#include "protocol/command_table.h"

namespace redarm {
namespace motion {

// Where joint targets go (the HerkuleX bus in the firmware, a recorder in tests).
class JointSink {
 public:
  // Joint angles in radians and the time to reach them; Ok or why nothing was sent.
  virtual proto::Err move(const float joint_rad[4], float duration_ms) = 0;
  virtual void stop() = 0;  // hold where they are, at once

 protected:
  ~JointSink() {}
};

// A line's segments: a little under the DRS-0101's 11.2 ms control period, so the servos get
// a new target at least every period (>= 89.3 Hz) even when a send is a loop pass late.
constexpr float kSegmentMs = 11.0f;
constexpr float kMaxPieceMs = 2844.8f;    // 254 ticks of 11.2 ms

class Executor {
 public:
  Executor() : sink_(nullptr), active_(false), blocks_done_(0), err_(proto::Err::Ok) {}
  void set_sink(JointSink* sink) { sink_ = sink; }
  // The joints' speed limits a line's segments keep (M203's, without M220's factor: the
  // planner's checks apply that); none set: segments are not paced.
  void set_limits(const SpeedLimits* lim) { lim_ = lim; }
  void reset(const PlanPose& at);
  void update(uint32_t now_us, Queue* q);
  // update() from inside a planner's IK (its polls): the selector's search is the planner's
  // then, so a segment that needs it (held psi failing) waits for the next plain update().
  void update_within_ik(uint32_t now_us, Queue* q);
  // Abort: the servos hold, the queue is cleared, the present pose is the estimate.
  void stop(Queue* q);
  bool active() const { return active_; }
  // When the next jog is due (board clock), while active: the next line segment or the end of
  // the block (where a queued block starts). The bus holds its polls back just before it.
  uint32_t next_due_us() const { return next_due_us_; }
  // Active, and its next jog due within window_us of now_us or overdue (it goes out in this
  // pass's update); overdue by more than a few segments means none is coming: false.
  bool jog_due_within(uint32_t now_us, int32_t window_us) const;
  // The next jog needs no IK: a line's next segment, worked out ahead. A planner's IK may
  // start shortly before it is due then; the jog goes out from the IK's polls.
  bool next_jog_ready() const {
    return active_ && cur_.kind == BlockKind::Line && !pacing() && seg_ < segs_ &&
           ahead_seg_ == seg_ + 1 && ahead_st_ == kin::IkStatus::Ok;
  }
  const PlanPose& now() const { return now_; }
  uint32_t blocks_done() const { return blocks_done_; }
  // A runtime error (IK failure mid-line, a refused jog): reported once, motion stopped.
  bool take_error(proto::Err* e, uint8_t* port);
  float segment_rate_hz() const;  // of the last line, measured
  // Line segments that asked a joint to move faster than its limit, so went out as paced
  // pieces (since boot).
  uint32_t segments_paced() const { return paced_; }
  // Longest IK of a segment since the last call (microseconds, board clock).
  uint32_t take_ik_max_us() {
    uint32_t v = ik_max_us_;
    ik_max_us_ = 0;
    return v;
  }

 private:
  void start(const Block& b, uint32_t at_us);
  bool step_joint(uint32_t t_us);
  bool step_line(uint32_t t_us);
  // IK of segment k (1..segs) of line b from `from`, given the joints of the one before.
  kin::IkStatus segment_ik(const Block& b, const kin::Pose& from, uint16_t segs, uint16_t k,
                           const kin::Joints& prev, kin::Joints* out);
  // The next queued line's start, worked out while this block runs once its end pose is
  // known (a line's last segment sent, a joint move started): FK of that pose and the first
  // segment's IK, ~2.5 ms on the AVR that would otherwise delay its first jog at the junction.
  void prepare_next(const Queue& q);
  // After segment seg_ (joints q) went out at at_us: the bookkeeping and the next one's IK.
  void segment_sent(const kin::Joints& q, uint32_t at_us);
  // How a segment from joints `from` to q goes out: whole when the joints' limits allow it
  // in dt_ms (pace_n 0), else as pace_n pieces a segment apart, `first` the first of them.
  // Worked out with the segment's IK, ahead, so that its jog alone is left for its time.
  struct SendPlan {
    uint16_t pace_n;
    kin::Joints first;
  };
  void plan_send(const kin::Joints& from, const kin::Joints& q, float dt_ms, float inv_dt_ms,
                 SendPlan* out) const;
  // Sends segment `due` of the block that began at base_us, from joints `from` to q, as
  // planned (pace_due sends the rest of a paced one, whose pieces span the time the limits
  // need). Returns how late (us) that makes the line.
  uint32_t send_segment(const kin::Joints& from, const kin::Joints& q, const SendPlan& plan,
                        float dt_ms, float inv_dt_ms, uint32_t at_us, uint32_t base_us,
                        uint16_t due);
  uint32_t segment_due_us() const;  // when the segment after seg_ (or the block's end) is due
  void pace_due(uint32_t now_us);
  bool pacing() const { return pace_k_ < pace_n_; }
  static constexpr int32_t kLongOverdueUs = 40000;
  void fail(proto::Err e, Queue* q);
  void send(const kin::Joints& q, float ms);
  void send(const float* joint_rad, float ms);

  JointSink* sink_;
  const SpeedLimits* lim_ = nullptr;
  bool within_ik_ = false;  // update_within_ik: line steps without the selector's search
  bool deferred_ = false;   // a segment needed it: no more tries until a plain update()
  bool active_;
  Block cur_;
  uint32_t start_us_;
  PlanPose from_, now_, to_;
  kin::Pose line_from_;
  kin::Joints seg_prev_, seg_next_;
  uint16_t pieces_, piece_;   // joint: pieces sent so far
  uint16_t segs_, seg_;       // line: segments sent so far
  // The next segment, solved right after the previous one was sent, with its send plan:
  // when it falls due only the jog remains to be sent (integer tests, no float), so its
  // time depends neither on a ~1.6 ms IK in that pass nor on the ~0.3 ms of a paced
  // segment's float work (which sent some 11.2 to 11.4 ms after the one before).
  uint16_t ahead_seg_;        // 0: none
  uint32_t pose_us_;          // when (block time) the pose estimate was last updated
  kin::IkStatus ahead_st_;
  kin::Joints ahead_q_;
  SendPlan ahead_plan_;
  uint32_t ahead_skip_us_ = 0;  // when the segment after it falls due (then it is late)
  float piece_ms_;
  uint32_t blocks_done_;
  proto::Err err_;
  uint8_t err_port_;
  uint32_t seg_count_, seg_first_us_, seg_last_us_;
  uint32_t ik_max_us_ = 0;
  uint32_t next_due_us_ = 0;
  // A paced segment: pace_n_ pieces a segment (seg_dt_ms_) apart from pace_from_ to
  // seg_next_, the first sent at pace_t0_us_; pace_k_ sent so far. seg_span_ms_: the present
  // segment's duration.
  uint16_t pace_n_ = 0, pace_k_ = 0;
  uint32_t pace_t0_us_ = 0, paced_ = 0;
  kin::Joints pace_from_;
  // The piece after pace_k_ (seg_next_ for the last), worked out once pace_k_ went out, and
  // when the one after it falls due (past then, pace_due skips to the piece due).
  kin::Joints pace_next_;
  uint32_t pace_skip_us_ = 0;
  void pace_ahead(float dt_ms);
  float seg_span_ms_ = 0, inv_seg_span_ms_ = 0;
  struct NextLine {
    const Block* block;  // the queue slot prepared for; nullptr: none
    kin::Pose from;
    uint16_t segs;
    float seg_dt_ms, inv_seg_dt_ms, inv_duration_ms;  // its divisions, done too
    kin::IkStatus st;
    kin::Joints q;  // its first segment
    SendPlan plan;  // and how it goes out
  } next_ = {nullptr, {0, 0, 0, 0}, 0, 0, 0, 0, kin::IkStatus::Ok, {{0, 0, 0, 0}}, {0, {{0, 0, 0, 0}}}};
  // Per block, so a pass multiplies instead of dividing (four float divisions, ~130 us on the
  // AVR, made every pass's length and so the segments' send times jitter by that much).
  float inv_duration_ms_ = 0;  // 0 when the block has no duration
  float seg_dt_ms_ = 0, inv_seg_dt_ms_ = 0;
};

}  // namespace motion
}  // namespace redarm
