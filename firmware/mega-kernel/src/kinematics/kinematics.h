// Kinematics of the planar 4R redundant arm (thesis ch. 2): FK, geometric IK, types, Jacobian.
// Portable C++14, no Arduino.h, no STL: built by avr-g++ (float == double there) and by g++
// for the native tests, which use the same float arithmetic.
#pragma once

#include <stdint.h>

namespace redarm {
namespace kin {

constexpr int kJointCount = 4;

// Link lengths, base height and joint limits; defaults come from config/arm.json.
struct ArmModel {
  float link_mm[kJointCount];  // l1..l4
  float base_height_mm;        // d1
  float min_rad[kJointCount];
  float max_rad[kJointCount];
};

// The thesis arm as described by config/arm.json (through arm_defaults.h).
const ArmModel& default_arm();

struct Joints {
  float rad[kJointCount];  // theta1..theta4
};

struct Pose {
  float x_mm;
  float y_mm;
  float z_mm;
  float phi_rad;  // tool orientation about Z: theta1 + theta2 + theta3 + theta4
};

// Solution types by the signs of theta2 and theta3 (thesis Fig. 2.5). An angle of exactly 0
// counts as positive ("R"): theta >= 0 is R, theta < 0 is L.
enum class SolutionType : uint8_t { RR = 0, RL = 1, LR = 2, LL = 3 };
typedef uint8_t TypeMask;  // bit (1 << type)
constexpr TypeMask kAllTypes = 0x0F;
constexpr TypeMask type_bit(SolutionType t) { return (TypeMask)(1u << (uint8_t)t); }

SolutionType classify(const Joints& q);
const char* type_name(SolutionType t);  // "RR", "RL", "LR", "LL"
// Parses "RR".."LL" (case-insensitive); returns false on anything else.
bool parse_type(const char* text, SolutionType* out);

bool within_limits(const ArmModel& arm, const Joints& q);

// FK by the DH chain of thesis eq. 2.2-2.4.
Pose forward(const ArmModel& arm, const Joints& q);

// Planar positions of the base, joints 2..4 and the tool: points[0] is the base (0, 0),
// points[4] the tool. For drawing and for collision checks of links as segments.
void joint_points(const ArmModel& arm, const Joints& q, float x_mm[5], float y_mm[5]);

enum class IkStatus : uint8_t {
  Ok = 0,
  InvalidInput,            // NaN, infinity, or a parameter out of range
  Unreachable,             // no configuration reaches the point, whatever the limits
  OutOfLimits,             // reachable geometrically, but not within the joint limits
  NoSolutionOfType,        // solutions exist, none of the allowed types
  OrientationOutOfLimits,  // position reachable, the required phi is not (theta4 limit)
  Aborted,                 // the abort poll (set_ik_abort_poll) asked to stop: nothing chosen
  Discontinuous,           // (motion::line_step) the type reaches the next point of a line
                           // only by another configuration: the arm would jump, not follow it
};
const char* ik_status_text(IkStatus s);

// A poll the slow searches call now and then (every few thousand cycles on the AVR): when
// it returns true they give up with IkStatus::Aborted and the current pose unchanged. The
// kernel passes "a real-time stop byte has arrived", so `!` is not held up by an IK that
// takes tens of milliseconds. nullptr (the default): never.
typedef bool (*IkAbortPoll)();
void set_ik_abort_poll(IkAbortPoll poll);
// The same poll, asked now, for a caller's own long loop of solves (a G1's check).
bool ik_abort_requested();

struct Solution {
  Joints q;  // theta4 = 0 unless an orientation was asked for
  SolutionType type;
  float psi_rad;  // orientation of link 3: theta1 + theta2 + theta3
};

// The thesis's sampled geometric IK: joint 3's end (the wrist) on the circle of radius l3
// around the wrist target at K angles psi_k = linspace(-pi, pi, K), both elbows solved,
// only solutions within limits kept. Writes at most max_out, returns how many were found
// (which may exceed max_out: the caller sees it was truncated), or -1 on invalid input.
int solve_sampled(const ArmModel& arm, float x_mm, float y_mm, int k_samples, Solution* out,
                  int max_out);

// Closed-form feasible intervals of psi per type at a point (no sampling): every boundary
// (reach, each joint limit, theta2 = 0 and theta3 = 0 where the type changes) is a circle
// intersection or an arccos, the pieces between them are tested at their midpoints and merged.
// Intervals lie in [-pi, pi], sorted, per type; one that ends at pi and one of the same type
// that starts at -pi are the same piece of the circle (kept apart, as sampling sees them);
// [a, a] is one isolated configuration (e.g. the arm stretched to full reach). theta4 = 0
// must be within its limit, as for solve_sampled.
// Ok when any type has an interval; Unreachable when no configuration reaches the point,
// OutOfLimits when none within the limits does; InvalidInput on NaN or infinity. out is
// always written (empty on failure).
constexpr int kMaxIntervalsPerType = 4;
struct Interval {
  float from_rad;
  float to_rad;
};
struct PsiIntervals {
  Interval items[4][kMaxIntervalsPerType];  // indexed by SolutionType
  uint8_t count[4];
};
IkStatus feasible_psi(const ArmModel& arm, float x_mm, float y_mm, PsiIntervals* out);
// Which types feasible_psi gives intervals for (and its status), a few times faster on the AVR:
// each psi piece between the fixed-point boundaries solved at its middle. A middle that misses
// by a hair (a possible sliver), no type at all, or an arm fixed point cannot hold: feasible_psi
// itself. It may not list a type that only an isolated point has (the stretched arm, theta2 =
// -0, at the edge of reach), which feasible_psi lists by the sign of a rounding.
IkStatus feasible_types_fast(const ArmModel& arm, float x_mm, float y_mm, TypeMask* types);

// A Cartesian target for the selector.
struct IkRequest {
  float x_mm;
  float y_mm;
  bool has_phi;  // when true, theta4 = phi - psi must respect its limit
  float phi_rad;
  TypeMask allowed;  // kAllTypes for any
};
struct IkResult {
  IkStatus status;
  Joints q;
  SolutionType type;
};

// The solution nearest (least sum |dtheta|) to `current`, among the allowed types.
//
// How (ik_select*.cpp), three paths, cheapest first:
// 1. tracking (ik_select_track.cpp): when `current` is the previous result, the arm is
//    linearised there without trigonometry; the least of sum |d_i + n_i dpsi| along the
//    self-motion tangent n is a weighted median of breakpoints; one exact trig-free solve.
// 2. local (ik_select_local.cpp): psi kept (clamped into the phi window), the current elbow
//    solved, then re-linearised first-order L1 steps until they stop.
// A local result is returned only when it matches its model and a bound proves nothing else
// is nearer: every solution has sum |dtheta| >= |dpsi| (the angles sum to psi) and one of the
// other elbow has |dtheta2| >= |theta2|. Being first order, they land within about 1e-3 rad
// (or 3 %) of the least sum (tested against 3. on random moves).
// 3. global (ik_select.cpp): the closed-form feasible_psi intervals of the allowed types are
//    searched (grid, then golden section about the best local minima), pruned by the same
//    bound. Large moves, infeasible or disallowed current elbows or types end here.
// Cost on the ATmega2560 (make bench-kin-avr): path 1 about 35,000 cycles, the global path
// 1.3 to 5.4 million; for interpolated lines use solve_track (about 16,000).
// theta4: phi - psi when phi is asked for, else kept at its current value (clamped into its
// limits). Without phi, (x, y) is the wrist (joint 4), as in solve_sampled.
// On failure q is `current` unchanged (theta4 clamped) and status says why.
IkResult solve_nearest(const ArmModel& arm, const IkRequest& req, const Joints& current);

// The same selection by a bounded fixed-point search, for the kernel's Cartesian targets
// (ik_fast*.cpp; about 1.7 ms for a far target on the ATmega2560, where solve_nearest takes
// up to 300): psi held,
// the breakpoints where theta2 or theta4 stay put, a grid over the psi arcs where the arm
// reaches (closed form) within the theta4 window and the |dpsi| bound, golden section about
// the best, then one precise solve of it (binary angles, within 1e-4 rad). Near the least
// sum, not certified: tested against solve_nearest_global. Among `allowed`, solutions of
// `prefer` types win when any exists (0: no preference); before it gives the preferred
// types up it solves every psi piece between the closed-form boundaries where feasibility
// can change (ik_boundaries.cpp) at its middle, so the type changes only when it must. When
// it finds nothing it returns solve_nearest's result, so reachability is never lost.
// The arm in fixed point for solve_nearest_fast, worked out now (about 20,000 cycles of float
// on the AVR, once per arm) rather than in the first solve: the kernel calls it at boot.
void prepare_fast_ik(const ArmModel& arm);
IkResult solve_nearest_fast(const ArmModel& arm, const IkRequest& req, const Joints& current,
                            TypeMask prefer = 0);
// A line's points with link 3 held at current's psi (theta1 + theta2 + theta3) and the elbow
// of `type`, for checking a G1's path (ik_fast_held.cpp): the tool from (x0, y0) to (x1, y1),
// phi from phi0 turning by dphi when has_phi, at fractions k / n for k = first..n, each solved
// in fixed point (about 1,500 cycles a point on the ATmega2560, the joints within 1e-3 rad).
struct LinePoints {
  float x0_mm, y0_mm, x1_mm, y1_mm;
  bool has_phi;
  float phi0_rad, dphi_rad;
  uint16_t n;
};
// Where a joint limit (or theta3's sign) or the edge of reach forbids the held psi, psi
// slides just far enough (Newton steps on the joints' rates; |P2| at its bound, closed form;
// at most 0.1 rad a point) and is held from there. Ok when every point is reached within the
// limits and of that type; else OutOfLimits or Unreachable for the first that is not even
// so (*next_k), Aborted when the abort poll (asked every few points) says stop, InvalidInput.
// *reached: the joints of the last point reached (theta4 as solve_nearest_fast's), current
// when none was.
IkStatus held_psi_run_fast(const ArmModel& arm, const LinePoints& line, uint16_t first,
                           const Joints& current, SolutionType type, uint16_t* next_k,
                           Joints* reached);
// What solve_nearest_fast did (for tests and benchmarks; not reentrant).
struct FastIkStats {
  uint32_t calls;
  uint32_t fallbacks;   // calls that ended in solve_nearest
  uint32_t type_checks;        // calls that solved every psi piece before a type change
  uint32_t exact_type_checks;  // of those, calls that asked solve_nearest (a possible sliver)
  uint16_t last_evals;  // evaluations of the last call's search
};
FastIkStats& fast_ik_stats();

// The same selection with the global path only (no fast local path): for tests and callers
// that want the exact least sum |dtheta| whatever it costs.
IkResult solve_nearest_global(const ArmModel& arm, const IkRequest& req, const Joints& current);

// Tracking, for the kernel's interpolated Cartesian steps: the solution that keeps psi (the
// orientation of link 3, and so of the tool: theta4 is kept, or phi - psi when phi is asked
// for) on the current elbow, when it is within the limits and of an allowed type. When a
// joint would cross its limit, psi turns just enough for it to stop 1e-4 rad inside (the arm
// slides along the limit); when that is not enough either, the result of solve_nearest.
// Holding the orientation is what a straight G1 line should do, and it is the cheapest
// solve: when `current` is the previous result of solve_track or solve_nearest it needs no
// sin, cos or atan2 (ik_track_cache.h; not reentrant).
IkResult solve_track(const ArmModel& arm, const IkRequest& req, const Joints& current);

// Cost used by the selector: sum over theta1..theta4 of |a - b|.
float joint_distance(const Joints& a, const Joints& b);

// The elbow of a two-link solution: R has theta2 >= 0, L has theta2 < 0.
enum class Elbow : uint8_t { R = 0, L = 1 };

// One two-link solve (the building block of every IK here): the wrist target (x, y) with link 3
// at orientation psi, one elbow. theta3 = psi - theta1 - theta2 wrapped to (-pi, pi], theta4 = 0.
// Returns false (q untouched) when the point is out of reach at this psi; limits not checked.
bool solve_at_psi(const ArmModel& arm, float x_mm, float y_mm, float psi_rad, Elbow elbow,
                  Joints* q);

// Angle wrapped to (-pi, pi].
float wrap_angle(float a_rad);

// Jacobian of (x, y, phi) w.r.t. theta1..theta4, row-major 3 x 4.
void jacobian(const ArmModel& arm, const Joints& q, float j[3][kJointCount]);
// Yoshikawa's manipulability sqrt(det(J J^T)) of the positioning chain theta1..theta3 (the
// 3 x 3 block of J; theta4 only turns the tool): equals l1*l2*|sin theta2| for this arm.
float manipulability(const ArmModel& arm, const Joints& q);
// The same measure over the full 3 x 4 Jacobian (theta4 included).
float manipulability_full(const ArmModel& arm, const Joints& q);

}  // namespace kin
}  // namespace redarm
