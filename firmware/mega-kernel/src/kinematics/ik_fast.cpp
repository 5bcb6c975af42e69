// The fixed-point selector: least sum |dtheta| by a bounded search of psi over the arcs the
// arm can reach (held psi, breakpoints, a grid, golden section), then one precise solve; the
// float selector (solve_nearest) only when this finds nothing.
// Speed over size here: on the AVR -Os turns every constant shift into a loop.
#pragma GCC optimize("O3")
#include "kinematics/ik_fast.h"
#include "kinematics/ik_fast_search.h"

#include "kinematics/ik_select.h"

namespace redarm {
namespace kin {
namespace fast {

Search g_search;

namespace {

uint8_t elbows_of(TypeMask m) {
  return (uint8_t)(((m & 0x3) ? 1 : 0) | ((m & 0xC) ? 2 : 0));  // RR, RL: elbow R; LR, LL: L
}

// A piece's share of the grid: round(len * grid_points / total), at least 1, by subtraction
// (a 32-bit division is about 600 cycles on the AVR).
uint8_t grid_share(uint16_t len, uint8_t grid_points, uint32_t total) {
  uint32_t share = fx::mul_u16_u16(len, grid_points) + total / 2;
  uint8_t k = 0;
  while (share >= total) {
    share -= total;
    ++k;
  }
  return k ? k : 1;
}

// About the best grid sample (elbow e, its neighbours' costs fp and fn on its piece): the
// vertex of the parabola through the three when both are feasible, one sample (golden
// section's three reach about the same sums: FastSelect's p90 excess 0.0048 -> 0.0049 rad),
// else golden section.
void refine(Search& s, uint32_t fp, uint32_t fn, uint8_t e, Bam psi, uint16_t step, uint32_t cost) {
  if (fp != kNoCost && fn != kNoCost) {
    const int32_t up = (int32_t)(fp - cost), un = (int32_t)(fn - cost);
    if (up + un > 0) {
      const int16_t r = fx::ratio_q15(up - un, 2 * (up + un));  // within +-1/2
      s.eval((Bam)(psi + shr15(fx::mul_s16_s16((int16_t)step, r))), (uint8_t)(1u << e));
      return;
    }
  }
  s.golden((Bam)(psi - step), (uint16_t)(2u * step), (uint8_t)(1u << e), kGoldenSteps);
}

void search(uint8_t elbows, uint8_t grid_points) {
  Search& s = g_search;
  s.load_arm();  // first: solve's golden section after an abort samples too
  if (detail::aborted()) return;  // its setup is float-free but not short: out at once
  const FxArm& a = *s.a;
  Target& t = s.t;
  // Held psi (into the theta4 window when phi is asked for), and the breakpoints where one
  // joint stays put: theta4 (psi = phi - theta4) and theta2 (|P2| as now).
  if (elbows & ~s.held_elbows) s.eval(held_psi(a, t), (uint8_t)(elbows & ~s.held_elbows));
  if (t.has_phi) s.eval((Bam)(t.phi - t.cur[3]), elbows);
  const fx::SinCos c2 = fx::sincos_q15(t.cur[1]);
  Bam bp[2];
  const int32_t r2_now = a.l1l2_sq + fx::mul_s16_s16(shr15(a.two_l1l2), c2.c);  // 2 l1 l2 < 2^31
  for (uint8_t i = psi_at_r2(a, t, r2_now, bp); i-- > 0;) s.eval(bp[i], elbows);
  // The grid over what is left to search.
  const uint16_t bound = s.pref.n ? (s.pref.c[0].cost < fx::kBamHalf ? (uint16_t)s.pref.c[0].cost
                                                                      : fx::kBamHalf)
                                  : fx::kBamHalf;
  static Arc pc[kMaxPieces];
  static uint8_t pe[kMaxPieces];
  const uint8_t np = sample_pieces(a, t, elbows, bound, pc, pe, kMaxPieces);
  uint32_t total = 0;
  for (uint8_t i = 0; i < np; ++i) total += pc[i].len;
  if (total == 0) return;
  s.grid.cost = s.grid.prev = s.grid.next = kNoCost;
  for (uint8_t i = 0; i < np; ++i) {
    // One piece (the common case) has all the grid: grid_share's answer without its loop.
    const uint8_t k = np == 1 ? grid_points : grid_share(pc[i].len, grid_points, total);
    s.eval_run(pc[i].from, div_by_small(pc[i].len, k), k, pe[i]);
  }
  if (s.grid.cost == kNoCost && !s.pref.n) {
    // Nothing feasible on the grid (a type feasible only near the edge of reach or between
    // limits): the points between its points and a quarter step from the ends, before a
    // type check (130,000 cycles) or the float selector (3 million) is asked. FastSelect's
    // fallbacks 7, 6, 1 -> 1, 3, 0; FastLines' float answers 277 -> 232.
    for (uint8_t i = 0; i < np; ++i) {
      const uint16_t len = pc[i].len;
      const uint8_t k = grid_share(len, grid_points, total);
      const uint16_t step = div_by_small(len, k);
      for (uint8_t j = 0; j <= k; ++j) {
        const uint16_t off = j == 0   ? (uint16_t)(step / 4)
                             : j == k ? (uint16_t)(len - step / 4)
                                      : (uint16_t)(step * j);
        s.eval((Bam)(pc[i].from + off), pe[i], step);
      }
    }
    return;
  }
  if (s.grid.cost == kNoCost) return;
  refine(s, s.grid.prev, s.grid.next, s.grid.elbow, s.grid.psi, s.grid.step, s.grid.cost);
}

// Precise solves of elbow e about psi (within kSliverReachBam), closing in on the violation:
// true with the first feasible one in *out. Coarse samples keep limits kCoarseMarginBam
// narrower and solve the two links coarsely near full stretch: a sliver of psi narrower than
// that margin (two joints on their limits at once, as a G1 sliding along a limit meets) has
// no feasible coarse sample, and near stretch a coarse sample can pass where the precise
// solve fails by a little. Either way the feasible psi lies within the coarse error of it.
__attribute__((noinline, cold)) bool close_in(Search& s, Bam psi, uint8_t e, Cand* out) {
  const uint8_t m = (uint8_t)(1u << e);
  Bam lo = (Bam)(psi - kSliverReachBam), hi = (Bam)(psi + kSliverReachBam);
  int8_t went = 0;  // the last step: -1 down (hi lowered), +1 up
  for (uint8_t k = 0; k < kPreciseSliverSteps; ++k) {
    const Bam mid = (Bam)(lo + (Bam)(hi - lo) / 2);
    Cand r[2], u[2];
    evaluate(*s.a, s.t, mid, m, r);
    ++s.evals;
    if (r[e].cost != kNoCost) return *out = r[e], true;
    if (r[e].violation == kNoCost) {
      // Out of reach: the edge of reach lies on the side the last step went toward.
      if (went == 0) return false;
      if (went < 0) lo = mid;
      else hi = mid;
      continue;
    }
    // Which side lowers the violation: one more solve a few binary angles up.
    evaluate(*s.a, s.t, (Bam)(mid + 4), m, u);
    ++s.evals;
    if (u[e].cost != kNoCost) return *out = u[e], true;
    if (u[e].violation < r[e].violation) lo = mid, went = 1;
    else hi = (Bam)(mid + 4), went = -1;
  }
  return false;
}

// Whether a precise solve of candidate b.c[i] is one finish takes: feasible, of an allowed
// type, as preferred as the sample was.
bool takes(const Search& s, const Best& b, uint8_t i, const Cand& r) {
  return r.cost != kNoCost && ((s.t.allowed >> r.type) & 1) &&
         s.preferred[r.type] == s.preferred[b.c[i].type];
}

// close_in about candidate b.c[i] (elbow e), taken as finish takes its precise solve (rare;
// out of line, so the common path stays as it was).
__attribute__((noinline, cold)) bool close_by_a_hair(Search& s, const Best& b, uint8_t i,
                                                     uint8_t e, Cand* out) {
  Cand r;
  if (!close_in(s, b.c[i].psi, e, &r) || !takes(s, b, i, r)) return false;
  *out = r;
  return true;
}

// The first candidate whose precise solve keeps the limits and type. One the precise solve
// misses by a hair (theta3 a few binary angles on the wrong side of 0, where the coarse
// atan2's 2e-3 rad decided the type) is closed in on before a costlier one is taken: a G1
// sliding along theta3 = 0 got the far branch of its type (1.6 rad away, error 27) where
// the nearest is 0.004 rad away.
bool finish(Search& s, const Best& b, Cand* out) {
  // Solved into *out itself (no copy of it): when none is taken, the caller drops *out.
  for (uint8_t i = 0; i < b.n; ++i) {
    const uint8_t e = (b.c[i].type & 2) ? 1 : 0;
    evaluate_elbow(*s.a, s.t, b.c[i].psi, e, out);
    if (takes(s, b, i, *out)) return true;
    if (out->violation <= kSliverCloseBam && i + 1 < b.n && close_by_a_hair(s, b, i, e, out))
      return true;
  }
  return false;
}

// When finish took none: the first candidate close_in brings within the limits (rare; out
// of line, so the common path stays as it was).
__attribute__((noinline, cold)) bool finish_closing_in(Search& s, const Best& b, Cand* out) {
  for (uint8_t i = 0; i < b.n; ++i) {
    Cand r;
    if (close_in(s, b.c[i].psi, (b.c[i].type & 2) ? 1 : 0, &r) && takes(s, b, i, r)) {
      *out = r;
      return true;
    }
  }
  return false;
}

// Nothing found at all: close_in about the held psi on the current elbow, where a step of a
// line lands when the last step's pose was on a limit (rare; out of line).
__attribute__((noinline, cold)) bool held_closing_in(Search& s, Cand* out) {
  const uint8_t e = (int16_t)s.t.cur[1] < 0 ? 1 : 0;
  Cand r;
  if (!close_in(s, held_psi(*s.a, s.t), e, &r) || !((s.t.allowed >> r.type) & 1)) return false;
  *out = r;
  return true;
}

// A type change on a sampled search's word alone could be one the exact selector would not
// make (a feasible sliver between samples): every piece between the boundaries is solved at
// its middle, for the preferred types (a few ms on the AVR; out of line, so that its
// arrays are not in solve's frame). 1: solve returns true (*out the float selector's answer),
// -1: solve returns false (a stop request), 0: solve goes on.
__attribute__((noinline)) int8_t check_types(Search& s, const ArmModel& arm,
                                                   const IkRequest& req, const Joints& current,
                                                   IkResult* out) {
  ++fast_ik_stats().type_checks;
  Cand mids[kKeep];
  uint32_t near_miss;
  const uint8_t nm = feasible_midpoints(*s.a, s.t, elbows_of(s.prefer), mids, kKeep, &near_miss);
  if (detail::aborted()) return -1;  // solve_nearest_fast says Aborted
  for (uint8_t i = 0; i < nm; ++i) s.pref.offer(mids[i]);
  if (!s.pref.n && near_miss <= kSliverBam) {
    // A piece missed by a hair: it may be a sliver (joints on their limits to within 1e-4
    // rad) that binary angles cannot resolve. The float selector decides (slow, rare).
    IkRequest r = req;
    r.allowed = s.prefer;
    ++fast_ik_stats().exact_type_checks;
    *out = solve_nearest(arm, r, current);
    // Ok: the type is kept after all; Aborted: a stop request, nothing more.
    if (out->status == IkStatus::Ok || out->status == IkStatus::Aborted) return 1;
  }
  if (!s.pref.n) {  // the type must change
    s.t.allowed = req.allowed;
    s.held_elbows = 0;  // solved for the preferred types only
    search(elbows_of(req.allowed), kGridPoints);
  }
  return 0;
}

}  // namespace

// Out of line: its locals are then off the stack when the float selector takes over.
__attribute__((noinline)) bool solve(const ArmModel& arm, const IkRequest& req,
                                     const Joints& current, TypeMask prefer, IkResult* out) {
  const FxArm& a = prepared_arm(arm);
  if (!a.usable) return false;
  Search& s = g_search;
  s.a = &a;
  s.pref.n = s.other.n = 0;
  s.evals = 0;
  if (!prepare_target(a, arm, req, current, &s.t)) return false;
  s.prefer = (prefer & req.allowed) ? (TypeMask)(prefer & req.allowed) : req.allowed;
  s.t.allowed = s.prefer;
  for (uint8_t i = 0; i < 4; ++i) s.preferred[i] = (s.prefer >> i) & 1;
  Cand c;
  s.held_elbows = 0;
  // A small move keeps the current type when it is preferred: the local path first. When it
  // gives up, its precise solve at the held psi is the search's first sample.
  if ((s.prefer >> type_of(s.t.cur[1], s.t.cur[2])) & 1) {
    Cand held;
    if (local(a, s.t, &c, &held)) {
      fast_ik_stats().last_evals = 0;
      return emit(a, req, current, s.t, c, out);
    }
    s.held_elbows = (int16_t)s.t.cur[1] < 0 ? 2 : 1;
    if (held.cost != kNoCost) s.keep(held);
  }
  // The preferred types alone first, then (only when they are not feasible at all) the others.
  s.by_violation = false;
  s.miss_score = kNoCost;
  search(elbows_of(s.prefer), kGridPoints);
  // Near the edge of the workspace a type may be feasible only on a sliver of psi that the
  // grid stepped over: when the best-looking miss could beat what was found, close in on it
  // (golden section on the violation).
  if (s.miss_score != kNoCost && (!s.pref.n || s.miss_score < s.pref.c[0].cost)) {
    s.by_violation = true;
    s.sliver_viol = kNoCost;
    s.golden((Bam)(s.miss_psi - s.miss_step), (uint16_t)(2u * s.miss_step),
             (uint8_t)(1u << s.miss_elbow), kSliverSteps);
    s.by_violation = false;
    Cand sliver;
    if (!s.pref.n && s.sliver_viol <= kSliverCloseBam &&
        close_in(s, s.sliver_psi, s.miss_elbow, &sliver))
      s.keep(sliver);
  }
  if (detail::aborted()) return false;  // solve_nearest_fast says Aborted
  if (!s.pref.n && s.prefer != req.allowed) {
    const int8_t checked = check_types(s, arm, req, current, out);
    if (checked) return checked > 0;
  }
  fast_ik_stats().last_evals = s.evals;
  if (detail::aborted()) return false;  // solve_nearest_fast says Aborted
  if (!finish(s, s.pref, &c) && !finish(s, s.other, &c) && !finish_closing_in(s, s.pref, &c) &&
      !finish_closing_in(s, s.other, &c) && !held_closing_in(s, &c))
    return false;
  polish_twice(a, s.t, &c);
  return emit(a, req, current, s.t, c, out);
}

}  // namespace fast
}  // namespace kin
}  // namespace redarm
