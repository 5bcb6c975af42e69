// held_psi_run_fast: a line's points at the current psi, one precise fixed-point evaluation
// each (no search: its state stays the selector's), the point stepped in 1/64 mm.
#pragma GCC optimize("O3")
#include "kinematics/ik_fast.h"
#include "kinematics/kin_internal.h"

namespace redarm {
namespace kin {

namespace {

constexpr float kQ22 = 64.0f * 65536.0f;  // 1/64 mm with 16 bits of fraction for the steps
constexpr float kBamQ12 = 65536.0f / (2.0f * 3.14159265f) * 4096.0f;
constexpr uint8_t kPollEvery = 4;  // points (about 0.3 ms on the AVR)

bool finite_line(const LinePoints& l) {
  using detail::finite_f;
  return finite_f(l.x0_mm) && finite_f(l.y0_mm) && finite_f(l.x1_mm) && finite_f(l.y1_mm) &&
         (!l.has_phi || (finite_f(l.phi0_rad) && finite_f(l.dphi_rad)));
}

}  // namespace

IkStatus held_psi_run_fast(const ArmModel& arm, const LinePoints& line, uint16_t first,
                           const Joints& current, SolutionType type, uint16_t* next_k,
                           Joints* reached) {
  using fast::Bam;
  *next_k = first;
  *reached = current;
  const fast::FxArm& a = fast::prepared_arm(arm);
  if (!a.usable || (uint8_t)type > (uint8_t)SolutionType::LL || !finite_line(line) ||
      line.n == 0 || first == 0 || first > line.n)
    return IkStatus::InvalidInput;
  const float inv_n = 1.0f / line.n, s0 = first * inv_n;
  const float dx = line.x1_mm - line.x0_mm, dy = line.y1_mm - line.y0_mm;
  // The first point as the float selector's request: current's binary angles, psi, limits.
  IkRequest req = {line.x0_mm + dx * s0, line.y0_mm + dy * s0, line.has_phi,
                   line.phi0_rad + line.dphi_rad * s0, type_bit(type)};
  fast::Target t;
  if (!fast::prepare_target(a, arm, req, current, &t)) {
    bool finite = true;
    for (int i = 0; i < kJointCount; ++i) finite = finite && detail::finite_f(current.rad[i]);
    return finite ? IkStatus::Unreachable : IkStatus::InvalidInput;
  }
  // The tool in 1/64 mm << 16 and phi in binary angles << 12, stepped by additions.
  int32_t x = (int32_t)(req.x_mm * kQ22), y = (int32_t)(req.y_mm * kQ22);
  const int32_t sx = (int32_t)(dx * inv_n * kQ22), sy = (int32_t)(dy * inv_n * kQ22);
  int32_t phi = (int32_t)(int16_t)t.phi * 4096;
  const int32_t sphi = line.has_phi ? (int32_t)(line.dphi_rad * inv_n * kBamQ12) : 0;
  const int16_t l4 = line.has_phi ? (int16_t)(arm.link_mm[3] * 64.0f + 0.5f) : 0;
  const int32_t reach2 = (a.reach_q6 + 64) * (a.reach_q6 + 64);
  const uint8_t e = (type == SolutionType::LR || type == SolutionType::LL) ? 1 : 0;
  fast::Cand last;
  bool any = false;
  uint16_t k = first;
  IkStatus st = IkStatus::Ok;
  for (; k <= line.n; ++k, x += sx, y += sy, phi += sphi) {
    if ((uint8_t)(k - first) % kPollEvery == kPollEvery - 1 && ik_abort_requested()) {
      st = IkStatus::Aborted;
      break;
    }
    int16_t wx = (int16_t)(x >> 16), wy = (int16_t)(y >> 16);
    if (l4) {  // the wrist: the tool less l4 along phi
      t.phi = (Bam)(phi >> 12);
      const fx::SinCos u = fx::sincos_q15(t.phi);
      wx = (int16_t)(wx - fast::shr15(fx::mul_s16_s16(l4, u.c)));
      wy = (int16_t)(wy - fast::shr15(fx::mul_s16_s16(l4, u.s)));
    } else if (line.has_phi) {
      t.phi = (Bam)(phi >> 12);
    }
    if (fx::mul_s16_s16(wx, wx) + fx::mul_s16_s16(wy, wy) > reach2) {
      st = IkStatus::Unreachable;
      break;
    }
    t.wx = wx;
    t.wy = wy;
    fast::Cand c[2];
    fast::evaluate(a, t, t.psi_cur, (uint8_t)(1u << e), c);
    if (c[e].cost == fast::kNoCost) {
      st = c[e].violation == fast::kNoCost ? IkStatus::Unreachable : IkStatus::OutOfLimits;
      break;
    }
    last = c[e];
    any = true;
  }
  *next_k = k;
  if (any) {
    IkResult r;
    if (!fast::emit(a, req, current, t, last, &r)) return IkStatus::OutOfLimits;  // never seen
    *reached = r.q;
  }
  return st;
}

}  // namespace kin
}  // namespace redarm
