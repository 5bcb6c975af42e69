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

// False when a joint is not finite. The cache holds only finite floats (rad_of_bam's, and a
// theta4 kept by emit from a current pose that passed this), so a hit needs no test.
bool current_bam(const Joints& q, Bam out[kJointCount]) {
  if (g_cache.valid && same_words(g_cache.rad, q.rad, sizeof(q.rad) / 4)) {
    memcpy(out, g_cache.bam, sizeof(g_cache.bam));
    return true;
  }
  for (int i = 0; i < kJointCount; ++i) {
    if (!finite_high(float_bits(q.rad[i]))) return false;
    out[i] = fx::bam_of_rad(q.rad[i]);
  }
  return true;
}

}  // namespace

bool prepare_target(const FxArm& a, const ArmModel& arm, const IkRequest& req,
                    const Joints& current, Target* t) {
  // x and y need no finite test: fixed_of_float refuses inf and NaN, which the wrist keeps.
  // Nor does current here (current_bam tests it on a cache miss): *t is not read after false.
  if ((req.has_phi && !finite_high(float_bits(req.phi_rad))) || !(req.allowed & kAllTypes) ||
      (req.allowed & ~kAllTypes))
    return false;
  float wx = req.x_mm, wy = req.y_mm;
  // l4 != 0 by its bits (either zero's are 0 but for the sign): a soft-float compare is a
  // libgcc call of about 50 cycles on the AVR.
  if (req.has_phi && (float_bits(arm.link_mm[3]) << 1) != 0) {
    detail::wrist_target(arm, req.x_mm, req.y_mm, true, req.phi_rad, &wx, &wy);
  }
  int32_t wx_q6, wy_q6;  // 1/64 mm, truncated
  const int32_t lim = a.reach_q6 + 64;
  if (!fx::fixed_of_float(wx, 6, lim, &wx_q6) || !fx::fixed_of_float(wy, 6, lim, &wy_q6))
    return false;
  t->wx = (int16_t)wx_q6;
  t->wy = (int16_t)wy_q6;
  set_wrist_polar(t);
  // lim^2 by a 16 x 16 multiply where it fits (a usable arm's always does): __mulsi3 is about
  // 75 cycles on the AVR.
  const int32_t lim2 =
      (uint32_t)lim < 0x10000u ? (int32_t)fx::mul_u16_u16((uint16_t)lim, (uint16_t)lim) : lim * lim;
  if (t->w2_q12 > lim2) return false;
  if (!current_bam(current, t->cur)) return false;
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

// Joint i of the answer, into the result and the cache as it is made (a copy after is a byte
// loop on the AVR); false when outside the limits, by their order keys worked out with the
// arm (the soft-float compares cost about 60 cycles each on the AVR).
inline bool put(const FxArm& a, uint8_t i, Bam b, float f, IkResult* out) {
  out->q.rad[i] = f;
  g_cache.rad[i] = f;
  g_cache.bam[i] = b;
  const int32_t v = float_order(f);
  return v >= a.lo_key[i] && v <= a.hi_key[i];
}

}  // namespace

bool emit(const FxArm& a, const IkRequest& req, const Joints& current, const Target& t,
          const Cand& c, IkResult* out) {
  g_cache.valid = false;  // until all of it is this answer's (a miss converts: the same angles)
  if (!put(a, 0, c.q[0], fx::rad_of_bam(c.q[0]), out) ||
      !put(a, 1, c.q[1], fx::rad_of_bam(c.q[1]), out) ||
      !put(a, 2, c.q[2], fx::rad_of_bam(c.q[2]), out))
    return false;
  // theta4: the answer's with phi, else the current one (clamped); without phi and unclamped
  // the current float is kept exactly, as the float selector keeps it.
  const Bam b3 = req.has_phi ? c.q[3] : t.cur[3];
  const float f3 = (req.has_phi || t.t4_clamped) ? fx::rad_of_bam(b3) : current.rad[3];
  if (!put(a, 3, b3, f3, out)) return false;
  out->type = (SolutionType)c.type;
  out->status = IkStatus::Ok;
  g_cache.valid = true;
  return true;
}

}  // namespace fast
}  // namespace kin
}  // namespace redarm
