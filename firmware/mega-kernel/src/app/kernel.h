// The kernel as a whole: its state, and the two entry points main.cpp calls.
#pragma once

#include <stdint.h>

#include "motion/executor.h"
#include "motion/planner.h"
#include "motion/queue.h"

namespace redarm {
namespace app {

#define REDARM_FIRMWARE_VERSION "0.1.0"

enum class State : uint8_t { Idle = 0, Moving, Holding, Stopped, Fault };
const char* state_name(State s);

struct Kernel {
  motion::Queue queue;
  motion::Planner planner;
  motion::Executor exec;
  bool torque_on;
  bool stopped;          // latched by ! / M112 / a runtime error, cleared by M999
  bool faulted;          // latched servo fault, cleared by M999
  // Per port: M112 lines already acted on as they came in (emergency_scan.h), whose own
  // line is still to run: it then only answers. Cleared by M999.
  uint8_t m112_early[2];
  // After a stop the servos hold where they are, not where the pose estimate put them: the
  // planned pose follows their reads once they are at rest (0: none owed; else since when).
  uint32_t resync_after_stop_us;
  bool check_mode;       // M2303
  bool relative;         // G91
  bool advanced_ok;      // M2304
  uint8_t type_policy;   // motion::TypePolicy
  float feed_per_min;    // modal F
  float speed_factor;    // M220, 0..1
  uint16_t status_interval_ms;  // M154
  uint16_t busy_interval_ms;    // M113
  uint32_t last_status_ms;
  uint8_t wifi_state;    // M2700 S
  uint8_t wifi_clients;
  uint32_t wifi_seen_ms;
  char fault_name[16];   // the latched fault, "none" when none
  uint8_t fault_joint;
  motion::PlanPose check_saved;  // planned pose when check mode was entered
  float check_saved_feed;        // and the modal F then: a dry run's F is not kept
  uint32_t loop_max_us;  // longest loop pass since the last M122
  uint32_t loop_count;   // passes since the last M122
  uint32_t loop_since_ms;
  uint32_t line_end_us;   // when the last line was taken from its port
  uint32_t line_to_jog_us;  // from that to the first jog it caused (M122)
  uint32_t jog_call_us;     // time spent in the bus driver's move() for that jog
  uint32_t parse_us;        // the last line's parse
  uint32_t handler_us;      // the last handler call
  bool want_fresh;          // set by a waiting M400 each pass: poll back to back
  uint8_t status_owed;      // ports whose `?` waits for a jog (bit per port)
};

Kernel& kernel();
State state();
const motion::SpeedLimits& speed_limits();

void begin();  // setup(): board, settings, bus, banner
// An idle executor starts the queue's next block now, so a move's jog goes out before its
// reply is written (the G0 newline-to-jog latency).
void kick_motion();
void step();   // loop(): one pass

// While on (the dispatcher, around a runs_ik command while the arm moves), the jogs due go
// out from the IK's abort polls, so a slow search (a type change's 9 ms, M2301's 15,
// solve_nearest's up to 190) does not hold a running line's segment up, and runs through.
void ik_sends_due_jogs(bool on);

// A jog is due within kOutputWindowUs: long output (a status line is about 3.6 ms of FK and
// formatting, M114 as much) waits for it, then has a segment's gap. Printed first, the web
// UI's status polls held a line's segments up: up to 17.7 ms between two S_JOGs.
constexpr int32_t kOutputWindowUs = 4500;
bool jog_before_output();
// While on, a segment that falls due while output waits for transmit-ring space goes out from
// the wait (a reply longer than the ring took tens of ms). Only around printing that changes
// nothing the executor uses: reports, the status line.
void reports_may_run_jogs(bool on);

// Actions shared by commands and real-time bytes.
void stop_motion(const char* reason, bool brake);  // ! / M112 / runtime error: latch stopped
void latch_fault(uint8_t joint, const char* name);
// The planned pose from what the servos measure (M17, M999, and once the servos have come to
// rest after a stop: cmd_power.cpp).
void resync_pose();

}  // namespace app
}  // namespace redarm
