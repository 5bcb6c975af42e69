// The fixed-point selector's border with floats: the request into 1/64 mm and binary angles
// (prepare_target), the answer back into radians (emit), and the last answer's binary angles
// kept between them, since the kernel passes that answer back as the next current pose.
#pragma GCC optimize("O3")
#include <string.h>

#include "common/float_bits.h"
#include "kinematics/ik_fast.h"
#include "kinematics/kin_internal.h"

namespace redarm {
namespace kin {
namespace fast {

namespace {

// Binary angles of the last result: the kernel passes it back as the next current pose, and
// converting floats costs more on the AVR than the compare.
struct BamCache {
  float rad[kJointCount];
  Bam bam[kJointCount];
  bool valid;
};
BamCache g_cache;

void current_bam(const Joints& q, Bam out[kJointCount]) {
  if (g_cache.valid && same_words(g_cache.rad, q.rad, sizeof(q.rad) / 4)) {
    memcpy(out, g_cache.bam, sizeof(g_cache.bam));
    return;
  }
  for (int i = 0; i < kJointCount; ++i) out[i] = fx::bam_of_rad(q.rad[i]);
}

}  // namespace

bool prepare_target(const FxArm& a, const ArmModel& arm, const IkRequest& req,
                    const Joints& current, Target* t) {
  using detail::finite_f;
  if (!finite_f(req.x_mm) || !finite_f(req.y_mm) || (req.has_phi && !finite_f(req.phi_rad)) ||
      !(req.allowed & kAllTypes) || (req.allowed & ~kAllTypes))
    return false;
  for (int i = 0; i < kJointCount; ++i) {
    if (!finite_f(current.rad[i])) return false;
  }
  float wx = req.x_mm, wy = req.y_mm;
  if (req.has_phi && arm.link_mm[3] != 0.0f) {
    detail::wrist_target(arm, req.x_mm, req.y_mm, true, req.phi_rad, &wx, &wy);
  }
  int32_t wx_q6, wy_q6;  // 1/64 mm, truncated
  if (!fx::fixed_of_float(wx, 6, a.reach_q6 + 64, &wx_q6) ||
      !fx::fixed_of_float(wy, 6, a.reach_q6 + 64, &wy_q6))
    return false;
  t->wx = (int16_t)wx_q6;
  t->wy = (int16_t)wy_q6;
  set_wrist_polar(t);
  if (t->w2_q12 > (a.reach_q6 + 64) * (a.reach_q6 + 64)) return false;
  current_bam(current, t->cur);
  // theta4 is kept (clamped into its limits) when no phi is asked for, as solve_nearest does.
  t->t4_clamped = (int16_t)t->cur[3] < a.lo[3] || (int16_t)t->cur[3] > a.hi[3];
  if ((int16_t)t->cur[3] < a.lo[3]) t->cur[3] = (Bam)a.lo[3];
  if ((int16_t)t->cur[3] > a.hi[3]) t->cur[3] = (Bam)a.hi[3];
  t->psi_cur = (Bam)(t->cur[0] + t->cur[1] + t->cur[2]);
  t->has_phi = req.has_phi;
  t->phi = req.has_phi ? fx::bam_of_rad(req.phi_rad) : 0;
  t->allowed = req.allowed;
  return true;
}

namespace {

// within_limits for a prepared arm, on the limits' order keys worked out with it: the same
// answer, where eight soft-float compares cost about 500 cycles on the AVR.
bool within_limits_keys(const FxArm& a, const Joints& q) {
  for (uint8_t i = 0; i < kJointCount; ++i) {
    const int32_t v = float_order(q.rad[i]);
    if (v < a.lo_key[i] || v > a.hi_key[i]) return false;
  }
  return true;
}

}  // namespace

bool emit(const FxArm& a, const IkRequest& req, const Joints& current, const Target& t,
          const Cand& c, IkResult* out) {
  for (int i = 0; i < 3; ++i) out->q.rad[i] = fx::rad_of_bam(c.q[i]);
  if (req.has_phi) out->q.rad[3] = fx::rad_of_bam(c.q[3]);
  else if (t.t4_clamped) out->q.rad[3] = fx::rad_of_bam(t.cur[3]);
  else out->q.rad[3] = current.rad[3];  // kept exactly, as the float selector keeps it
  if (!within_limits_keys(a, out->q)) return false;
  out->type = (SolutionType)c.type;
  out->status = IkStatus::Ok;
  memcpy(g_cache.rad, out->q.rad, sizeof(out->q.rad));
  memcpy(g_cache.bam, c.q, sizeof(c.q));
  if (!req.has_phi) g_cache.bam[3] = t.cur[3];
  g_cache.valid = true;
  return true;
}

}  // namespace fast
}  // namespace kin
}  // namespace redarm
