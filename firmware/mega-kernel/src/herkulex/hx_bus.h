// Non-blocking HerkuleX bus driver: owns the servo bus, runs init/torque/clear sequences,
// sends synchronised S_JOG moves, polls status round-robin and reports faults as values.
// The kernel calls update(now_us) from its loop; nothing here waits or reads a clock.
// Portable C++14, no Arduino.h, no STL.
#pragma once

#include <stdint.h>

#include "herkulex/hx_codec.h"
#include "herkulex/hx_protocol.h"

namespace redarm {
namespace herkulex {

// The bus as bytes: the board gives Serial1, tests and the simulator give fakes.
class ByteLink {
 public:
  // Queue bytes for transmission (at most 24 at a time; must not block for long).
  virtual void write(const uint8_t* bytes, uint8_t n) = 0;
  // One received byte if one is waiting.
  virtual bool read(uint8_t* b) = 0;

 protected:
  ~ByteLink() {}
};

constexpr uint8_t kMaxServos = 4;

enum class HxError : uint8_t {
  Ok = 0,
  Busy,             // another operation is running; try again after busy() clears
  BadArgument,      // NaN, joint index, duration beyond 254 ticks, length too big
  OutOfRange,       // the goal maps outside the servo's calibrated range: nothing sent
  NotReady,         // init has not completed
  TorqueOff,        // move refused: torque is not on, the servo would ignore the jog
  Faulted,          // a fault is latched: clear() first
  NoReply,          // no ACK after the retries
  BadChecksum,      // ACKs arrived, every one corrupted
  BadReply,         // ACKs arrived from the right servo with a malformed layout
  TorqueRefused,    // torque written but the servo did not take it
  InputVoltage,     // status error 0x01
  PotLimit,         // 0x02
  OverTemperature,  // 0x04
  Overload,         // 0x10
  DriverFault,      // 0x20
  EepDistorted,     // 0x40
};
const char* error_name(HxError e);  // stable lower-case names, e.g. "overload"
// The most serious hardware fault in a status error byte, Ok when none (0x08 is not one).
HxError fault_from_status(uint8_t status_error);

// Per-joint calibration: joint angle -> servo angle = direction * joint_deg + zero_deg.
struct JointCal {
  uint8_t id;         // servo ID (default 1..4)
  int8_t direction;   // +1 or -1
  float zero_deg;     // servo angle from its centre (count 512) at joint angle 0
  uint16_t min_count; // calibrated range allowed by the kernel (intersected with the servo's)
  uint16_t max_count;
};

struct BusConfig {
  uint32_t baud;             // wire rate for timeouts (117647 on the Mega at "115200"), >= 39063
  uint16_t reply_margin_us;  // servo latency allowance beyond wire time
  uint8_t max_retries;       // extra attempts after the first
  uint8_t init_torque;       // Torque value set by init (Torque::Free/Brake/On)
  uint16_t gap_us;           // idle time between two packets (servo digestion)
};
BusConfig default_bus_config();  // 117647 baud, 3000 us margin, 2 retries, Brake, 200 us gap

// What the driver last learnt about one servo.
struct ServoState {
  uint8_t status_error;
  uint8_t status_detail;
  uint8_t torque;           // RAM 52 as read back
  uint8_t voltage_raw;      // V = 0.074 * raw
  uint8_t temperature_raw;  // raw ADC (0xDF = 85 C)
  uint16_t count;           // calibrated position, 10 bits
  uint16_t min_count;       // effective range (kernel's JointCal intersected with the servo's)
  uint16_t max_count;
  // The servo's own alarm limits (RAM 5..7, read at init; factory values until then): a
  // cleared error whose cause is still measured is a fault that persists.
  uint8_t max_temperature_raw;
  uint8_t min_voltage_raw;
  uint8_t max_voltage_raw;
  uint32_t updated_us;      // when the last good ACK arrived
  uint32_t asked_us;        // when its request was sent (what it measured is from after this)
  bool seen;                // at least one good ACK since init
  HxError fault;            // latched until clear(); Ok when none
};

struct Fault {
  uint8_t joint;  // 0-based index into the JointCal table
  uint8_t id;
  HxError error;
  uint8_t status_error;
  uint8_t status_detail;
};

struct BusStats {
  uint32_t requests;
  uint32_t replies;
  uint32_t timeouts;
  uint32_t retries;
  uint32_t bad_checksums;
  uint32_t jogs;
  uint32_t invalid_packet_flags;  // servo reported 0x08 (we corrupted a request): auto-cleared
};

enum class Memory : uint8_t { Ram = 0, Eep = 1 };

class Bus {
 public:
  Bus();
  // Takes the link and a copy of the calibration of `count` (1..4) joints.
  HxError begin(ByteLink* link, const JointCal* joints, uint8_t count, const BusConfig& cfg);
  void set_calibration(uint8_t joint, const JointCal& cal);  // takes effect at the next init

  // Drive everything: received bytes, timeouts, retries, the next request. Call every loop.
  void update(uint32_t now_us);

  // Sequences (start now, finish in update()); Ok = accepted, Busy if one is running.
  // init: per servo ACK policy 1, clear status, torque = cfg.init_torque, read limits, range
  // and status. It starts afresh as clear() does: latched faults go, a servo failing again
  // latches again.
  HxError start_init(uint32_t now_us);
  // Every servo, verified by reading RAM 52 back. Free/Brake work before init and pre-empt a
  // running sequence; On needs a completed init and no latched fault.
  HxError set_torque(Torque t, uint32_t now_us);
  // Clear status on every servo and the latched faults; a cause still measured (temperature,
  // voltage beyond the servo's limits) is latched again at once, not 504 ms later.
  HxError clear(uint32_t now_us);
  HxError read_register(uint8_t joint, Memory m, uint8_t addr, uint8_t len, uint32_t now_us);
  HxError write_register(uint8_t joint, Memory m, uint8_t addr, const uint8_t* bytes,
                         uint8_t len, uint32_t now_us);
  bool busy() const { return op_ != kOpNone; }
  bool jog_waiting() const { return jog_pending_; }  // a jog queued behind a transaction
  HxError result() const { return result_; }  // outcome of the last finished sequence
  const uint8_t* read_bytes() const { return reg_buf_; }  // read_register's bytes
  bool ready() const { return ready_; }  // init succeeded

  // One synchronised S_JOG to every joint (broadcast): joint angles in degrees and the move
  // time, rounded to 11.2 ms ticks (max 2844.8 ms). Validated in full before anything is sent.
  HxError move(const float* joint_deg, float duration_ms, uint32_t now_us);
  // The same from joint angles in radians (the kernel's unit): one multiplication and one
  // addition per joint (the degree path costs twice that on the AVR, on every jog). Counts
  // may differ from move()'s by rounding only where an angle falls on a count's edge. When
  // the bus is free the header goes out before the counts are computed (validated first).
  HxError move_rad(const float* joint_rad, float duration_ms, uint32_t now_us);
  // Stop at once: S_JOG with the stop flag, servos hold where they are (tags carry the last
  // measured positions; servos never heard from are left out). Pre-empts any transaction.
  HxError stop(uint32_t now_us);

  // Round-robin status polling (RAM_READ 52, 8 bytes: torque .. position + status).
  // period_us = gap between two poll requests; 0 = off.
  void set_poll_period_us(uint32_t period_us) { poll_period_us_ = period_us; }

  // Results.
  uint8_t count() const { return count_; }
  const ServoState& servo(uint8_t joint) const { return servo_[joint]; }
  float position_deg(uint8_t joint) const;  // joint angle from the last polled count
  bool in_position(uint8_t joint) const;
  bool all_in_position() const;
  bool faulted() const;  // any servo has a latched fault
  bool take_fault(Fault* out);  // the next fault not yet reported; false when none
  const BusStats& stats() const { return stats_; }

  // Conversions with a joint's calibration; false when outside its range (or NaN).
  bool joint_to_count(uint8_t joint, float joint_deg, uint16_t* count) const;
  float count_to_joint(uint8_t joint, uint16_t count) const;
  static uint8_t ms_to_ticks(float ms);  // rounded, saturating at 254
  static float min_duration_ms(float delta_deg);  // at the servo's maximum speed

 private:
  enum Op : uint8_t { kOpNone, kOpInit, kOpTorque, kOpClear, kOpRead, kOpWrite };
  enum Unit : uint8_t { kUnitNone, kUnitOp, kUnitPoll };
  HxError start_op(Op op, uint32_t now_us);
  void drain_rx(uint32_t now_us);
  void handle_packet(const Packet& p, uint32_t now_us);
  void handle_status(uint8_t joint, uint8_t status_error, uint8_t status_detail);
  void fail_attempt(uint32_t now_us);
  void start_next(uint32_t now_us);
  bool op_request(uint32_t now_us);
  void op_reply(const Ack& a);
  void op_next_joint(HxError e);
  void send(Unit unit, uint8_t joint, uint8_t reply_len, uint32_t now_us);
  void send_jog(uint32_t now_us);
  void latch(uint8_t joint, HxError e);
  void forget_faults();  // the latched faults and what was reported of them (init, clear)
  HxError measured_condition(uint8_t joint) const;
  uint32_t wire_us(uint8_t bytes) const;
  // After servo_[joint].min/max_count change, and after refresh_map (the angle bounds
  // depend on both).
  void refresh_bounds(uint8_t joint);
  void refresh_map(uint8_t joint);     // after cal_[joint] changes
  void refresh_rad_bounds(uint8_t joint);
  int32_t edge_key(uint8_t joint, int32_t in, int32_t out, int32_t guess) const;
  bool count_ok(uint8_t joint, float rad) const;
  void to_counts(const float* joint_rad, uint16_t* counts) const;
  uint8_t jog_body();
  HxError move_check(float duration_ms) const;
  void queue_jog(const uint16_t* counts, float duration_ms, uint32_t now_us);

  ByteLink* link_;
  BusConfig cfg_;
  JointCal cal_[kMaxServos];
  ServoState servo_[kMaxServos];
  // The effective range as floats (min, max + 1), so move() converts no integers (~5 us each
  // on the AVR, eight per jog).
  float lo_f_[kMaxServos];
  float hi_f_[kMaxServos];
  uint32_t lo_bits_[kMaxServos];    // the same bounds as IEEE bit patterns (both >= 0)
  uint32_t hi_bits_[kMaxServos];
  float rad_scale_[kMaxServos];     // counts per joint radian, with the direction
  float count_offset_[kMaxServos];  // count + 0.5 at joint angle 0
  // The joint angles (order keys, -0 == +0) whose counts are in range, for joints with a bit
  // in rad_exact_ (refresh_rad_bounds): the range test before a jog's header goes out.
  int32_t rad_lo_key_[kMaxServos];
  int32_t rad_hi_key_[kMaxServos];
  uint8_t rad_exact_;
  uint8_t rad_exact_all_;  // the bits of all count_ joints
  uint8_t count_;
  uint16_t byte_us_q8_;  // one byte's wire time in 1/256 us
  BusStats stats_;

  uint8_t tx_[32];  // the one TX buffer (largest packet: S_JOG of 4 = 24 bytes)
  uint8_t rx_buf_[24];  // largest expected ACK data: RAM_READ of 8 bytes = 12
  Parser parser_;
  uint32_t tx_free_us_;  // when the bytes written so far have left the UART

  // Transaction in flight (a request that expects an ACK).
  bool waiting_;
  Unit unit_;
  uint8_t wait_joint_;
  uint8_t wait_cmd_;
  uint8_t wait_addr_;
  uint8_t wait_len_;  // a read's length: tx_ may hold a jog sent while the reply is awaited
  uint8_t failures_;  // failed attempts of the current unit
  bool saw_bad_checksum_;
  bool saw_bad_reply_;
  uint32_t sent_us_;
  uint32_t timeout_us_;

  // Pending jog (compact; built into tx_ when the bus is free).
  bool jog_pending_;
  bool stop_pending_;
  uint8_t jog_ticks_;
  uint16_t jog_count_[kMaxServos];

  // Sequence state.
  Op op_;
  uint8_t op_joint_;  // joint being worked on; op_last_ for single-joint operations
  uint8_t op_last_;
  uint8_t op_step_;
  uint8_t op_torque_;
  Memory op_mem_;
  uint8_t op_addr_;
  uint8_t op_len_;
  uint8_t reg_buf_[8];
  HxError result_;
  bool ready_;
  uint8_t torque_;  // what we last commanded and verified

  uint32_t poll_period_us_;
  uint32_t last_poll_us_;
  uint8_t poll_joint_;
  uint8_t clear_pending_;  // bit per joint: 0x08 seen, clear status when the bus is free
  uint8_t fault_reported_;  // bit per joint
};

}  // namespace herkulex
}  // namespace redarm
