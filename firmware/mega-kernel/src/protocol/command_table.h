// The one command table of the kernel: codes, words, flags and help (tools/gen_protocol.py
// turns it into docs/protocol.md and docs/protocol.json; CI fails when they are stale).
// Each entry: X(letter, number, flags, "words", "summary", "help").
// Words are "L:type:unit:help" separated by '|'; type is float, int or type (RR..LL text);
// unit may be empty. Help texts avoid '|' and double quotes (the generator splits on them).
// Only the letters reach the firmware (a constexpr mask); the texts stay in the docs.
#pragma once

#include <stdint.h>

#define REDARM_PROTOCOL_VERSION 1
#define REDARM_LINE_MAX 96  // characters before '\n', checksum and line number included

// Flags, as named in protocol.json.
#define REDARM_FLAGS(F)                                                                     \
  F(kQueued, 0x01, "queued", "goes into the motion queue; ok means accepted, not done")     \
  F(kSync, 0x02, "sync", "waits until the queue is empty and motion has ended, then runs")  \
  F(kStoppedOk, 0x04, "allowed_when_stopped", "runs in the stopped and fault states")       \
  F(kTorque, 0x08, "needs_torque", "refused with error:18 while the motors are off")        \
  F(kWaits, 0x10, "waits", "the final reply comes when the action has finished")            \
  F(kSettings, 0x20, "settings", "changes settings in RAM; M500 stores them")                \
  F(kIk, 0x40, "runs_ik",                                                                   \
    "runs the IK (up to ~10 ms on the AVR): while the arm moves, it runs only between jogs")

// Shared word specs.
#define RA_W_POSE                                                                          \
  "X:float:mm:tool X, absolute (G91: relative); left out keeps its value|"                 \
  "Y:float:mm:tool Y; left out keeps its value|"                                           \
  "Z:float:mm:Z stage height through the calibrated FT90M mapping; allowed in both modes|" \
  "R:float:deg:tool orientation phi = A+B+C+D about Z; left out keeps phi when D allows; within +-3600|"  \
  "A:float:deg:joint theta1 (joint-space move); left out keeps its value|"                 \
  "B:float:deg:joint theta2|C:float:deg:joint theta3|D:float:deg:joint theta4|"            \
  "F:float:mm/min:feed rate, modal (G1 Cartesian: tool speed; joint moves: deg/min)|"      \
  "T:type::solution type for this move only (RR, RL, LR, LL), overrides M2300"
#define RA_W_JOINTS4_TYPED(type, what, unit)                                      \
  "A:" type ":" unit ":" what " of theta1|B:" type ":" unit ":" what " of theta2|" \
  "C:" type ":" unit ":" what " of theta3|D:" type ":" unit ":" what " of theta4"
#define RA_W_JOINTS4(what, unit) RA_W_JOINTS4_TYPED("float", what, unit)

#define REDARM_COMMANDS(X)                                                                    \
  X(G, 0, kQueued | kTorque | kIk, RA_W_POSE, "rapid move, joints interpolated",                    \
    "Cartesian (X Y [Z] [R]) or joint space (A B C D), never both (error:11). A Cartesian "  \
    "target takes the IK solution of least joint motion (a bounded fixed-point search, "     \
    "within 0.006 rad of the exact least sum in 9 moves of 10), keeping the current type "  \
    "whenever it is feasible (see M2300). All joints start and arrive together at the "      \
    "speed of the slowest, "                                                                  \
    "each within its M203 limit times M220. An unreachable target is an error and nothing "  \
    "moves. A T word with no coordinate (G0 TLL) moves to the present point in that type "  \
    "(words left out keep their value).")                                                    \
  X(G, 1, kQueued | kTorque | kIk, RA_W_POSE, "linear move: the tool follows the straight line",    \
    "Cartesian: interpolated on board every 11 ms or less with IK at each point, at F mm/min "     \
    "(the Z stage's travel counted in the path; G1 Z alone moves the stage at F), capped by " \
    "the joint and Z speed limits; the solution type never changes along a line: a "         \
    "line that needs a change is refused (error:14) before anything moves. Joint space: "    \
    "like G0 at F deg/min for the joint that moves most.")                                   \
  X(G, 4, kQueued, "P:float:ms:dwell time|S:float:s:dwell time in seconds",                  \
    "dwell", "Waits in queue order; the ok comes at once.")                                  \
  X(G, 28, kQueued | kTorque, "", "home: every joint to 0, Z and gripper to their home",      \
    "A joint-space move to theta = 0 (the arm stretched along +X), then Z to its home "      \
    "height and the gripper to its home opening (config/arm.json).")                         \
  X(G, 90, kStoppedOk, "", "absolute coordinates (default)", "Modal, per kernel.")            \
  X(G, 91, kStoppedOk, "", "relative coordinates",                                           \
    "Modal: X Y Z R A B C D of later moves add to the planned position.")                    \
  X(M, 17, kSync, "", "motors on", "Torque on for the four joint servos and the FT90M PWM.") \
  X(M, 18, kSync | kStoppedOk, "", "motors off",                                             \
    "Torque free: the joints can be moved by hand (teach-in with M2410). PWM off.")          \
  X(M, 110, kStoppedOk, "N:int::the number of this line; the next must be N+1",              \
    "set the line number",                                                                    \
    "Per port. Also accepted as N<n> M110*<cs>. Starts the port's numbered mode, as a "       \
    "numbered line does.")                                                                    \
  X(M, 112, kStoppedOk, "", "emergency stop",                                                \
    "Motion ends, the queue is cleared, the joint servos brake (repeated until every servo "  \
    "reads Brake back, @warn brake:retrying if the first try fails); state stopped until M999. " \
    "It acts as its bytes come in, as ! does (a line M112 or N<n> M112*<cs>), not after the "  \
    "lines queued or held ahead of it; its own ok follows theirs.")                          \
  X(M, 113, kStoppedOk, "S:float:s:interval (0 = off, default 2)",                           \
    "busy keepalive interval", "While a command waits (M400, M2412...) the port receives "   \
    "@busy lines at this interval.")                                                         \
  X(M, 114, kStoppedOk, "", "report the position",                                           \
    "Data line X: Y: Z: R: A: B: C: D: G: type: (planned end of the queue), then "           \
    "MA: MB: MC: MD: measured by the servos when known.")                                    \
  X(M, 115, kStoppedOk, "", "firmware information",                                          \
    "First line FIRMWARE_NAME:redarm with version, protocol, line and queue sizes, free "    \
    "RAM and the stack margin; Cap: lines follow.")                                          \
  X(M, 122, kStoppedOk, "", "diagnostics",                                                   \
    "Data lines: per servo status bytes, voltage, temperature, faults; bus counters; serial " \
    "overruns and dropped lines per port; RAM and stack margin; loop time.")                 \
  X(M, 154, kStoppedOk, "S:float:s:interval (0 = off)", "periodic status report",            \
    "Sends @status to both ports at this interval, like Marlin M154.")                       \
  X(M, 203, kSync | kSettings, RA_W_JOINTS4("maximum speed", "deg/s")                        \
    "|Z:float:mm/s:maximum speed of the Z stage",                                            \
    "maximum speeds", "Each within the joint's limit from config/arm.json. A joint's mean "  \
    "speed over a move: within each S_JOG the servo's own profile (Acceleration Ratio 25 %, "  \
    "its default: a quarter of the playtime to speed up, a quarter to slow down) peaks at up " \
    "to 4/3 of it (less past 2 s, the ramps capped at 504 ms), so a hard peak limit wants "   \
    "M203 at 3/4 of that limit.")                                                             \
  X(M, 206, kSync | kSettings, RA_W_JOINTS4("zero offset", "deg"), "joint zero offsets",     \
    "Servo angle at joint angle 0 (calibration). The bus is re-initialised: motors off, "  \
    "send M17.")                                           \
  X(M, 220, kStoppedOk, "S:float:%:speed factor, 1..100", "speed factor",                    \
    "Scales the speed of later moves.")                                                      \
  X(M, 280, kQueued, "P:int::0 = Z stage, 1 = gripper|S:float::Z in mm or gripper opening in %", \
    "FT90M servo position", "In queue order, motors on (M17). Without S: reports the planned "  \
    "position as a data line.") \
  X(M, 400, kWaits | kStoppedOk, "", "wait for the queue to empty",                          \
    "The ok comes when every queued move has ended and every servo has been read since "     \
    "(so M114's MA..MD are where the motion ended; @busy meanwhile); error:26 if stopped.")  \
  X(M, 500, kSync | kStoppedOk, "", "save settings to EEPROM",                               \
    "Check mode (M2303): ok, nothing is written.")                                           \
  X(M, 501, kSync | kStoppedOk, "", "load settings from EEPROM",                             \
    "A corrupt or old image leaves the defaults and an @warn event.")                        \
  X(M, 502, kSync | kStoppedOk, "", "reset settings to defaults", "RAM only; M500 stores.")   \
  X(M, 503, kStoppedOk, "", "print settings", "As data lines that are themselves commands.") \
  X(M, 569, kSync | kSettings, RA_W_JOINTS4("direction (+1 or -1)", ""), "joint directions",  \
    "Servo direction per joint (calibration). Motors off afterwards, as for M206.")                                              \
  X(M, 999, kStoppedOk, "", "leave the stopped or fault state",                              \
    "Clears servo status and latched faults (re-initialising the bus when a servo was "      \
    "missing), restores torque as it was; error:17 with a new @fault if a fault persists "   \
    "(a servo still silent, a temperature or voltage still beyond the servo's limits).")     \
  X(M, 2232, kQueued, "V:int::1 = close, 0 = open", "gripper open/close (uArm style)",       \
    "Same as M280 P1 S0 / S100.")                                                            \
  X(M, 2300, kStoppedOk, "T:type::RR, RL, LR, LL, ANY or KEEP",                              \
    "solution type policy for Cartesian moves",                                              \
    "ANY (default): keep the current type when the target allows it, else the nearest "     \
    "solution of any type. KEEP: never change type (error:14). RR..LL: only that type. "     \
    "Without T: reports the policy.")                                                        \
  X(M, 2301, kStoppedOk | kIk, "X:float:mm:target X|Y:float:mm:target Y|R:float:deg:orientation|"  \
    "T:type::required type", "reachability and IK query (nothing moves)",                    \
    "ok reach:1 types:RR,RL A: B: C: D: type: with the solution a G0 would take, or the "   \
    "error it would give.")                                                                  \
  X(M, 2302, kStoppedOk, RA_W_JOINTS4("angle", "deg"), "forward kinematics query",           \
    "ok X: Y: R: type: for the given joints (left out: current).")                           \
  X(M, 2303, kStoppedOk, "S:int::1 = on, 0 = off", "check mode (dry run)",                   \
    "Moves are validated (IK, limits, types) and update the planned position, but nothing "  \
    "is queued or moves. Leaving check mode restores the real planned position. Nothing "   \
    "is written to the EEPROM either: M500, M2410 and M2413 reply as usual and store nothing. " \
    "Settings in RAM (M203, M206, M502, M569, M2510...) still change.")                      \
  X(M, 2304, kStoppedOk, "S:int::1 = on, 0 = off", "free slots in each ok",                  \
    "ok Q:<free queue slots> N:<line> on every reply (Marlin ADVANCED_OK).")                 \
  X(M, 2410, kSync, "S:int::sequence 0..7|L:int::1 = replay with a G1 line",                 \
    "record the current pose into a sequence",                                               \
    "Appends the pose (joints, Z, gripper) to sequence S in EEPROM. With the motors off, "   \
    "the pose is read from the servos (teach-in by hand). L other than 0 or 1 is error:10. " \
    "Check mode (M2303): the planned pose is checked and the reply is as for a real append, " \
    "but nothing is written.")                                                               \
  X(M, 2411, kStoppedOk, "S:int::sequence 0..7", "list sequences",                           \
    "Without S: one data line per sequence and the free points; with S: its points.")        \
  X(M, 2412, kWaits | kTorque | kIk, "S:int::sequence 0..7|L:int::repeat count (default 1)", \
    "play a sequence", "Queues its points as moves; the ok comes once the last is queued. "  \
    "While the arm moves, each point is planned between two jogs, as a G1 would be. No "    \
    "speed is stored: G0 points run at the joints' M203 speeds, G1 points at the modal F.")  \
  X(M, 2413, kSync | kStoppedOk, "S:int::sequence 0..7 (left out: all)", "clear sequences",  \
    "One sequence: the log is compacted in the background, one EEPROM byte per loop pass "    \
    "(up to seconds); real-time bytes and the other port stay live, the ok comes when done. " \
    "Check mode (M2303): S is checked, nothing is erased.")                                  \
  X(M, 2510, kSync | kSettings | kStoppedOk, RA_W_JOINTS4_TYPED("int", "HerkuleX servo ID (1..253)", ""), \
    "joint servo IDs", "Distinct whole IDs; takes effect at once (the bus is re-initialised: "  \
    "motors off, send M17). Runs when stopped or faulted too: a wrong ID's no_reply fault "    \
    "is mended by M2510 with the right one, then M999.")                                      \
  X(M, 2520, kSync | kSettings, "P:int::0 = Z stage, 1 = gripper|"                            \
    "L:int:us:pulse at Z min / gripper closed|H:int:us:pulse at Z max / gripper open",       \
    "FT90M pulse calibration", "Whole pulses between 500 and 2500 us, L and H distinct "      \
    "(H below L reverses the servo). With neither, one data line P: L: H: (the calibration).") \
  X(M, 2700, kStoppedOk, "S:int::0 = Wi-Fi down, 1 = up, 2 = a client connected|"            \
    "C:int::connected clients",                                                              \
    "Wi-Fi link state (sent by the D1 mini)",                                                \
    "Drives the Wi-Fi LED (D23); the LED goes off 15 s after the last M2700.")

// Error codes: X(code, name, "text", "meaning"). Codes are stable: never renumber.
#define REDARM_ERRORS(X)                                                                     \
  X(1, unknown_command, "unknown command", "the letter and number are not in the table")    \
  X(2, syntax, "malformed line", "a word is not a letter followed by a number")             \
  X(3, line_too_long, "line too long", "more than line_max characters before the newline")  \
  X(4, bad_character, "bad character", "a byte outside printable ASCII (noise, wrong baud)") \
  X(5, checksum, "checksum mismatch", "numbered line with a wrong *checksum: resend")        \
  X(6, line_number, "line number out of sequence", "N is not the expected one, or a *checksum came without N: resend") \
  X(7, no_checksum, "numbered line without checksum", "N<n> needs *<xor>: resend")          \
  X(8, missing_word, "missing word", "a word the command needs is not there")               \
  X(9, bad_word, "word not accepted", "the command does not take this letter")              \
  X(10, bad_value, "bad value", "a number out of range, not finite, or a bad type name")    \
  X(11, mixed_coordinates, "Cartesian and joint words mixed", "X/Y/R with A/B/C/D")         \
  X(12, unreachable, "target unreachable", "outside the workspace, whatever the limits")    \
  X(13, joint_limits, "outside the joint limits", "no configuration within the limits")     \
  X(14, wrong_type, "no solution of the allowed type", "needs a forbidden type change")     \
  X(15, orientation, "orientation unreachable", "the point is, R is not (theta4 limit)")    \
  X(16, stopped, "stopped: send M999", "after ! or M112 motion commands are refused")       \
  X(17, fault, "servo fault: send M999",                                                     \
    "a latched servo fault refuses motion, and ends a command waiting when it is latched")   \
  X(18, motors_off, "motors off: send M17", "motion needs torque on")                       \
  X(19, servo_bus, "servo bus error", "a servo did not answer or refused the command")      \
  X(20, storage, "storage error", "EEPROM full or damaged")                                 \
  X(21, no_sequence, "no such sequence", "empty or out of range")                           \
  X(22, duplicate_word, "word given twice", "a letter appears twice in the line")           \
  X(23, not_implemented, "not implemented yet", "in the table, not in this build")          \
  X(24, busy, "busy", "another waiting command of this port is running")                    \
  X(25, overflow, "input overflow", "bytes were lost (receive buffer full) in this line")   \
  X(26, aborted, "aborted by stop",                                                          \
    "a waiting command ended by ! or M112, or a move whose IK was still running ended by !") \
  X(27, configuration_jump, "the line leaves its configuration",                             \
    "a G1 point its type reaches only by another configuration: the arm would jump")

// Real-time bytes, acted on in the receive interrupt before line assembly.
#define REDARM_REALTIME(X)                                                               \
  X('!', stop, "stop at once: motion ends, servos hold, the queue is cleared; state "   \
    "stopped until M999 (lines still in flight are refused with error:16)")             \
  X('?', status, "one @status line at once, even when the queue is full")

// Unsolicited lines: @<kind> KEY:VALUE ..., sent to both ports.
#define REDARM_EVENTS(X)                                                                  \
  X(boot, "after reset: firmware, protocol version, reset cause, settings source")       \
  X(status, "state: X: Y: Z: R: A: B: C: D: G: type: Q: (on ?, and periodic with M154)") \
  X(busy, "keepalive while a command of this port waits (M113)")                         \
  X(fault, "a servo fault: motion stopped, state fault until M999")                      \
  X(stop, "motion stopped by ! or M112, or by a runtime error (reason:)")                \
  X(error, "an error during motion, after the line was accepted (code: text:)")          \
  X(warn, "a warning: settings reset to defaults, EEPROM image old or corrupt, sequence log lost, M112's brake retried...")

namespace redarm {
namespace proto {

enum CommandFlag : uint8_t {
#define RA_FLAG_ENUM(name, bit, json, help) name = bit,
  REDARM_FLAGS(RA_FLAG_ENUM)
#undef RA_FLAG_ENUM
};

enum class Err : uint8_t {
  Ok = 0,
#define RA_ERR_ENUM(code, name, text, meaning) name = code,
  REDARM_ERRORS(RA_ERR_ENUM)
#undef RA_ERR_ENUM
};

// Bit (letter - 'A') set for every word letter of a spec string, computed at compile time.
constexpr uint32_t word_mask(const char* spec) {
  uint32_t mask = 0;
  bool at_start = true;
  for (const char* p = spec; *p; ++p) {
    if (at_start && *p >= 'A' && *p <= 'Z') mask |= (uint32_t)1 << (*p - 'A');
    at_start = (*p == '|');
  }
  return mask;
}

// Letters whose type field starts with `type0` ('i' int, 't' type name, 'f' float).
constexpr uint32_t word_mask_of_type(const char* spec, char type0) {
  uint32_t mask = 0;
  const char* item = spec;
  for (const char* p = spec;; ++p) {
    if (*p == '|' || *p == 0) {
      if (item[0] >= 'A' && item[0] <= 'Z' && item[1] == ':' && item[2] == type0) {
        mask |= (uint32_t)1 << (item[0] - 'A');
      }
      if (*p == 0) break;
      item = p + 1;
    }
  }
  return mask;
}

}  // namespace proto
}  // namespace redarm
