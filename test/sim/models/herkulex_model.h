// Host-side model of HerkuleX DRS-0101 servos on one bus: bytes in with timestamps, ACK bytes
// out with timestamps, registers, motion, status bits and fault injection.
// Follows shared/reference/herkulex-drs0101.md; [INF] behaviours are switches in ServoOptions.
// Host C++14 (STL allowed; never built for the AVR). Self-contained: it shares no code with the
// firmware's codec, so the two check each other.
#pragma once

#include <stdint.h>

#include <deque>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace hxmodel {

// What to do with a jog goal outside Min/Max Position (reference §6 #16, [INF]).
enum class OutOfRangeGoal : uint8_t {
  ClampAndFlag,  // default: clamp to the range and set Status Error 0x02 (POT limit)
  Clamp,         // clamp silently
  Ignore,        // drop the tag and set 0x02
};

// Switches for behaviour the reference marks [INF] or leaves open; defaults in docs/herkulex.md.
struct ServoOptions {
  double reply_latency_s = 200e-6;  // end of request -> start of the ACK's first byte
  bool reply_on_invalid = false;    // bad checksum / unknown cmd / bad range: no reply (§6 #4)
  bool foreign_bad_checksum_flags = false;  // a corrupted frame for another pID sets our bits
  bool persisting_conditions_reassert = true;  // a cleared but present condition comes back
  OutOfRangeGoal out_of_range = OutOfRangeGoal::ClampAndFlag;
  bool acceleration_profile = true;  // trapezoid from Acceleration Ratio / Max Accel Time
  bool collide_replies = true;       // overlapping ACKs (broadcast STAT) AND together on the wire
  bool stop_flag_holds = true;       // SET bit 0 stops where the servo is (false: flag ignored,
                                     // the tag's JOG value is the goal as usual)
  double boot_time_s = 0.1;          // REBOOT: deaf for this long, then EEP -> RAM
  uint8_t temperature_raw = 0x60;    // room temperature, raw ADC (85 C = 0xDF)
  uint8_t voltage_raw = 100;         // 7.4 V at 0.074 V per count
  uint8_t ack_policy_lag_stats = 0;  // §6 #15c: a new ACK policy holds after this many STATs
};

struct TimedByte {
  double t_s;  // the byte is complete on the wire at this time
  uint8_t b;
};

class Servo {
 public:
  Servo(uint8_t id, const ServoOptions& opt);

  // One byte of the bus at t_s (every servo hears every byte). Appends any ACK to `reply`,
  // returning the time its first byte starts (or a negative value when there is none).
  double on_byte(uint8_t b, double t_s, std::vector<uint8_t>* reply);
  void advance(double t_s);  // motion, condition timers, garbage timeout

  // State.
  uint8_t id() const { return ram_[0]; }
  uint8_t ram(uint8_t addr) const { return ram_[addr]; }
  uint8_t eep(uint8_t addr) const { return eep_[addr]; }
  void set_ram(uint8_t addr, uint8_t v) { ram_[addr] = v; }  // test set-up, bypasses checks
  uint16_t calibrated_count() const;  // quantised position, what RAM 58 reports (& 0x3FF)
  float position_deg() const;         // (calibrated count - 512) * 0.325, quantised
  double exact_position_count() const { return pos_ + push_now_; }
  bool moving() const;
  bool in_position() const;
  uint8_t torque() const { return ram_[52]; }
  uint8_t status_error() const { return ram_[48]; }
  uint8_t status_detail() const;  // with the live moving / inposition / motor-on bits
  const ServoOptions& options() const { return opt_; }
  ServoOptions& options() { return opt_; }
  uint32_t packets_executed() const { return executed_; }

  // Fault injection.
  void set_silent(bool on) { silent_ = on; }           // executes, never answers
  void set_disconnected(bool on) { disconnected_ = on; }  // hears nothing at all
  void set_corrupt_rate(double p, uint32_t seed = 1);  // probability an ACK gets one bit flipped
  void set_position_junk(uint16_t bits) { junk_ = (uint16_t)(bits & 0xFC00); }  // §6 #15a
  // §6 #15b: firmware 0.90 sometimes sends a garbage Packet Size byte in RAM_READ ACKs (the
  // checksums still cover the true size). Probability per read ACK.
  void set_bad_size_rate(double p) { bad_size_p_ = p; }
  // A hardware condition (Status Error bits, e.g. 0x10 overload, 0x04 temperature) present
  // from t_on to t_off (t_off <= t_on: a one-shot event). While present it (re)asserts.
  void schedule_condition(uint8_t error_bits, double t_on, double t_off);
  // An external force holding the output `offset_deg` off its trajectory from t_on to t_off;
  // with torque on for longer than Overload Detection Period it raises overload.
  void schedule_push(float offset_deg, double t_on, double t_off);
  // End every injected fault at t_s: conditions and pushes stop, silence and corruption off.
  // The status bits they raised stay set until the host clears them, as on a real servo.
  void end_faults(double t_s);

 private:
  struct Condition {
    uint8_t bits;
    double t_on, t_off;
    bool fired;
    double cleared_at;
  };
  struct Push {
    float offset_count;
    double t_on, t_off;
  };
  void reset_registers(bool keep_position);
  void load_ram_from_eep();
  double execute(double t_s, std::vector<uint8_t>* reply);
  void exec_write(bool eep, const uint8_t* d, uint8_t n);
  bool exec_read(bool eep, const uint8_t* d, uint8_t n, std::vector<uint8_t>* reply);
  void exec_jog(bool individual, const uint8_t* d, uint8_t n, double t_s);
  void start_move(uint16_t goal, uint8_t ticks, uint8_t set, double t_s);
  void stop_here(double t_s);
  void flag(uint8_t err, uint8_t detail);
  void raise(uint8_t err_bits, double t_s);
  void write_torque(uint8_t v);
  void finish_ack(std::vector<uint8_t>* reply, size_t start);
  double traj_at(double t_s, double* vel) const;
  void update_pushes(double t_s);

  ServoOptions opt_;
  uint8_t ram_[74];
  uint8_t eep_[54];
  // Framing.
  uint8_t rx_[224];
  uint16_t rx_len_ = 0;
  double rx_last_t_ = 0;
  double last_t_ = 0;
  double deaf_until_ = -1;
  bool reboot_pending_ = false;
  uint8_t acting_policy_ = 1;  // the ACK policy in force (lags RAM 1 by ack_policy_lag_stats)
  uint8_t policy_stats_left_ = 0;
  // Motion (absolute counts; the calibrated count is absolute - CalDiff).
  double pos_ = 512;          // where the trajectory puts the output
  double from_ = 512, goal_ = 512;
  double t0_ = 0, t_acc_ = 0, t_total_ = 0;
  bool has_goal_ = false;
  bool turn_mode_ = false;
  uint8_t pending_mode_ = 0;
  double turn_vel_ = 0;  // counts per second in turn mode
  double push_now_ = 0;
  double overload_since_ = -1;
  std::vector<Condition> conditions_;
  std::vector<Push> pushes_;
  // Faults.
  bool silent_ = false, disconnected_ = false;
  double corrupt_p_ = 0;
  double bad_size_p_ = 0;
  std::mt19937 rng_;
  uint16_t junk_ = 0;
  uint32_t executed_ = 0;
};

// Four (or any number of) servos on one bus at one baud rate.
class BusModel {
 public:
  explicit BusModel(const std::vector<uint8_t>& ids = {1, 2, 3, 4}, double baud = 117647.0,
                    const ServoOptions& opt = ServoOptions());

  // A byte the MCU transmitted, complete on the wire at t_s (non-decreasing times).
  void on_mcu_byte(uint8_t b, double t_s);
  // The next reply byte if it is complete on the wire by now_s.
  bool next_reply_byte(double now_s, uint8_t* b);
  double next_reply_time() const;  // when the next reply byte completes; < 0 when none
  void advance(double t_s);        // move every servo to t_s

  double byte_time_s() const { return 10.0 / baud_; }
  size_t size() const { return servos_.size(); }
  Servo* servo(int id);  // by current ID; nullptr when absent
  Servo& at(size_t i) { return *servos_[i]; }
  float position_deg(int id);  // servo angle from centre, quantised; NAN when absent

  // Fault injection by ID (false when no such servo). Also by spec string, for the harness's
  // command line and scripts; grammar in docs/herkulex.md, e.g. "silent:2", "corrupt:3:0.1",
  // "overload:1@2.5", "overtemp:4@3.0-8.0", "push:2:15@1.0-3.0", "disconnect:1", "junk:1:0x6000",
  // "badsize:1:0.05", "clear:2".
  bool apply_fault(const std::string& spec, double now_s, std::string* err);

  // The harness's vocabulary (test/sim/harness/bus.cpp), by bus index: "silent" (arg 1/0),
  // "corrupt" (rate), "overload", "overheat" (until "clear"), "push" (deg, until "clear"),
  // "voltage", "driver", "disconnect" (1/0), "junk" (bits), "badsize" (rate), "clear".
  // msg gets a one-line result.
  bool inject(int index, const char* what, double arg, double now_s, char* msg, int len);
  int count() const { return (int)servos_.size(); }
  uint8_t id(int index) const { return servos_[index]->id(); }
  double angle_deg(int index) const { return servos_[index]->position_deg(); }
  int take_reply(double now_s, uint8_t* out, int max);  // every byte complete by now_s

 private:
  void queue_reply(const std::vector<uint8_t>& bytes, double start_s);

  double baud_;
  std::vector<std::unique_ptr<Servo>> servos_;
  std::deque<TimedByte> out_;
  double tx_free_s_ = 0;  // when the servos' line is next idle
  std::vector<uint8_t> scratch_;
};

}  // namespace hxmodel
