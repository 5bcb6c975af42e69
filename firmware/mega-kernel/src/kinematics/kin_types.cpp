// Solution types, limits, status texts and angle wrapping.
#include "kinematics/kin_internal.h"

namespace redarm {
namespace kin {

using detail::kPi;
using detail::kTwoPi;

SolutionType classify(const Joints& q) {
  // 0 counts as R; NaN compares false and lands on R too (callers reject NaN before).
  const uint8_t l2 = q.rad[1] < 0.0f ? 1 : 0;
  const uint8_t l3 = q.rad[2] < 0.0f ? 1 : 0;
  return (SolutionType)(l2 * 2 + l3);
}

const char* type_name(SolutionType t) {
  switch (t) {
    case SolutionType::RR: return "RR";
    case SolutionType::RL: return "RL";
    case SolutionType::LR: return "LR";
    case SolutionType::LL: return "LL";
  }
  return "??";
}

bool parse_type(const char* text, SolutionType* out) {
  if (text == nullptr) return false;
  uint8_t bits = 0;
  for (int i = 0; i < 2; ++i) {
    const char c = text[i];
    if (c == 'L' || c == 'l') bits = (uint8_t)(bits * 2 + 1);
    else if (c == 'R' || c == 'r') bits = (uint8_t)(bits * 2);
    else return false;
  }
  if (text[2] != '\0') return false;
  if (out != nullptr) *out = (SolutionType)bits;
  return true;
}

bool within_limits(const ArmModel& arm, const Joints& q) {
  for (int i = 0; i < kJointCount; ++i) {
    if (!detail::in_limit(arm, i, q.rad[i])) return false;  // NaN fails here too
  }
  return true;
}

const char* ik_status_text(IkStatus s) {
  switch (s) {
    case IkStatus::Ok: return "ok";
    case IkStatus::InvalidInput: return "invalid input (NaN, infinity or out of range)";
    case IkStatus::Unreachable: return "target out of reach";
    case IkStatus::OutOfLimits: return "target reachable only outside the joint limits";
    case IkStatus::NoSolutionOfType: return "no solution of the requested type";
    case IkStatus::OrientationOutOfLimits: return "orientation not reachable within the limits";
    case IkStatus::Aborted: return "aborted by a stop request";
    case IkStatus::Discontinuous: return "the line leaves its configuration (a jump)";
  }
  return "unknown";
}

float wrap_angle(float a_rad) {
  // The common case (at most one turn off) without fmod: it is costly on the AVR.
  if (a_rad > kPi) {
    a_rad -= kTwoPi;
    if (a_rad > kPi) a_rad = fmod(a_rad + kPi, kTwoPi) - kPi;
  } else if (a_rad <= -kPi) {
    a_rad += kTwoPi;
    if (a_rad <= -kPi) a_rad = fmod(a_rad - kPi, kTwoPi) + kPi;
  }
  // fmod's rounding can leave the value one ulp outside: fold once more.
  if (a_rad > kPi) a_rad -= kTwoPi;
  if (a_rad <= -kPi) a_rad += kTwoPi;
  return a_rad;
}

float joint_distance(const Joints& a, const Joints& b) {
  float sum = 0.0f;
  for (int i = 0; i < kJointCount; ++i) sum += fabs(a.rad[i] - b.rad[i]);
  return sum;
}

}  // namespace kin
}  // namespace redarm
