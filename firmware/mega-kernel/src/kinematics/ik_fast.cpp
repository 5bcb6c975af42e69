// The fixed-point selector: least sum |dtheta| by a bounded search of psi over the arcs the
// arm can reach (held psi, breakpoints, a grid, golden section), then one precise solve; the
// float selector (solve_nearest) only when this finds nothing.
// Speed over size here: on the AVR -Os turns every constant shift into a loop.
#pragma GCC optimize("O3")
#include "kinematics/ik_fast.h"

#include "kinematics/ik_select.h"

namespace redarm {
namespace kin {
namespace fast {

namespace {

constexpr uint8_t kGridPoints = 6;  // psi samples spread over the reachable arcs
static_assert(kGridPoints <= 6, "div_by_small: magic numbers for 1..6");
constexpr uint8_t kSliverSteps = 14;      // golden section on the violation about the nearest miss
constexpr uint8_t kGoldenSteps = 3;  // refinement evaluations about the best sample
constexpr uint8_t kKeep = 3;         // best candidates kept for the precise solve
constexpr uint8_t kMaxPieces = 8;
constexpr uint16_t kSliverReachBam = 48;  // the coarse atan2's error (2e-3 rad) and its margin
constexpr uint8_t kPreciseSliverSteps = 5;  // halvings of 2 kSliverReachBam: to 3 binary angles
// A sliver search whose least coarse violation (summed over the joints) is at most this,
// about 0.05 rad, may have stepped over a sliver: close_in. The misses of a type that is not
// feasible at all (before a type check) are larger; closing in there cost the bench's type
// checks 15,000 cycles (10 precise solves) for nothing, and no line step needed more.
constexpr uint32_t kSliverCloseBam = 16 * kCoarseMarginBam;

// A sample worth solving precisely (finish solves it again: its psi and type are all it needs).
struct Pick {
  uint32_t cost;
  Bam psi;
  uint8_t type;
};

struct Best {
  Pick c[kKeep];
  uint8_t n;
  // least_slot unrolled for three, fields moved one by one: its struct moves were byte loops
  // on the AVR, about 45 cycles a sample. The same order: ties after those kept before.
  void offer(uint32_t cost, Bam psi, uint8_t type) {
    static_assert(kKeep == 3, "unrolled for three");
    uint8_t i = n;
    if (i < kKeep) ++n;
    else if (cost >= c[2].cost) return;
    else i = 2;
    if (i == 2 && c[1].cost > cost) move_up(1), i = 1;
    if (i == 1 && c[0].cost > cost) move_up(0), i = 0;
    c[i].cost = cost;
    c[i].psi = psi;
    c[i].type = type;
  }
  void move_up(uint8_t i) {
    c[i + 1].cost = c[i].cost;
    c[i + 1].psi = c[i].psi;
    c[i + 1].type = c[i].type;
  }
  void offer(const Cand& x) { offer(x.cost, x.psi, x.type); }
};

// Static, as the search below: on the AVR a stack frame past 64 bytes costs four extra
// instructions per access, a static two cycles.
Sample g_sample;

struct Search {
  const FxArm* a;
  Target t;
  TypeMask prefer;  // types that win over the others when any is found
  bool preferred[4];  // prefer's bits by type: a variable shift loops on the AVR
  Best pref, other;
  uint16_t evals;
  uint8_t held_elbows;  // elbows whose held psi is already offered (the local path solved it)
  uint32_t last[2];  // of the last eval(), per elbow: cost, or violation when by_violation
  bool by_violation;
  // The infeasible sample that looks best (least miss_score), for the sliver search.
  uint32_t miss_score;
  Bam miss_psi;
  uint8_t miss_elbow;
  uint16_t miss_step;
  // The sliver search's least violation so far and where.
  uint32_t sliver_viol;
  Bam sliver_psi;

  void eval(Bam psi, uint8_t elbows, uint16_t step = 0) {
    // A stop request makes every sample from then on "nothing". Polled every 4th sample
    // (about 0.15 ms apart; a poll with its call was some 45 cycles, 0.7 k of a far target's
    // IK): a stop that comes meanwhile costs at most three samples, and the jogs due while
    // the IK runs go out from the polls well within their 3 ms lead.
    if ((++evals & 3) == 1 && detail::aborted()) {
      last[0] = last[1] = kNoCost;
      return;
    }
    sample(*a, t, psi, elbows, &g_sample);
    take<0>(elbows, psi, step);
    take<1>(elbows, psi, step);
  }
  // A feasible configuration: among the preferred types' best, or the others'.
  void keep(uint32_t cost, Bam psi, uint8_t type) {
    (preferred[type] ? pref : other).offer(cost, psi, type);
  }
  void keep(const Cand& x) { keep(x.cost, x.psi, x.type); }
  // One elbow of the sample just taken, by a constant index: on the AVR the fields are then
  // direct addresses, not pointers kept in the frame. An elbow left out is unreachable.
  template <uint8_t e>
  void take(uint8_t elbows, Bam psi, uint16_t step) {
    if (!((elbows >> e) & 1)) {
      last[e] = kNoCost;
      return;
    }
    const Sample& out = g_sample;
    const uint32_t cost = out.cost[e];
    last[e] = by_violation ? out.violation[e] : cost;
    if (by_violation && out.violation[e] < sliver_viol) {
      sliver_viol = out.violation[e];
      sliver_psi = psi;
    }
    if (cost != kNoCost) {
      keep(cost, psi, out.type[e]);
    } else if (step && out.violation[e] != kNoCost && out.miss[e] < miss_score) {
      miss_score = out.miss[e];
      miss_psi = psi;
      miss_elbow = e;
      miss_step = step;
    }
  }
  // Golden section on one elbow (a mask) over [from, from + len], of the cost or violation.
  void golden(Bam from, uint16_t len, uint8_t elbow, uint8_t steps) {
    const uint8_t e = elbow == 1 ? 0 : 1;
    uint16_t lo = 0, hi = len;
    uint16_t x1 = fx::mulhi_u16_u16(len, 25033u), x2 = (uint16_t)(len - x1);
    eval((Bam)(from + x1), elbow);
    uint32_t f1 = last[e];
    eval((Bam)(from + x2), elbow);
    uint32_t f2 = last[e];
    for (uint8_t k = 2; k < steps && hi - lo > 2; ++k) {
      if (by_violation && (f1 == 0 || f2 == 0)) return;  // in the sliver: all it wants
      if (f1 <= f2) {
        hi = x2, x2 = x1, f2 = f1;
        x1 = (uint16_t)(lo + fx::mulhi_u16_u16((uint16_t)(hi - lo), 25033u));
        eval((Bam)(from + x1), elbow);
        f1 = last[e];
      } else {
        lo = x1, x1 = x2, f1 = f2;
        x2 = (uint16_t)(hi - fx::mulhi_u16_u16((uint16_t)(hi - lo), 25033u));
        eval((Bam)(from + x2), elbow);
        f2 = last[e];
      }
    }
  }
};

Search g_search;  // one solve at a time (the kernel's loop); static for the addressing

uint8_t elbows_of(TypeMask m) {
  return (uint8_t)(((m & 0x3) ? 1 : 0) | ((m & 0xC) ? 2 : 0));  // RR, RL: elbow R; LR, LL: L
}

void search(uint8_t elbows, uint8_t grid_points) {
  if (detail::aborted()) return;  // its setup is float-free but not short: out at once
  Search& s = g_search;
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
  uint16_t best_step = 0;
  Bam best_psi = 0;
  uint8_t best_elbow = 0;
  uint32_t best_cost = kNoCost;
  for (uint8_t i = 0; i < np; ++i) {
    // round(len * grid_points / total) (at most grid_points) by subtraction: a 32-bit
    // division is about 600 cycles on the AVR.
    uint32_t share = fx::mul_u16_u16(pc[i].len, grid_points) + total / 2;
    uint8_t k = 0;
    while (share >= total) {
      share -= total;
      ++k;
    }
    if (k == 0) k = 1;
    const uint16_t step = div_by_small(pc[i].len, k);
    for (uint8_t j = 0; j < k; ++j) {
      const Bam psi = (Bam)(pc[i].from + step / 2 + (uint16_t)(step * j));
      s.eval(psi, pe[i], step);
      if (s.last[0] < best_cost) {
        best_cost = s.last[0];
        best_psi = psi;
        best_elbow = 0;
        best_step = step;
      }
      if (s.last[1] < best_cost) {
        best_cost = s.last[1];
        best_psi = psi;
        best_elbow = 1;
        best_step = step;
      }
    }
  }
  if (best_cost != kNoCost) {
    s.golden((Bam)(best_psi - best_step), (uint16_t)(2u * best_step), (uint8_t)(1u << best_elbow),
             kGoldenSteps);
  }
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
  for (uint8_t i = 0; i < b.n; ++i) {
    Cand r[2];
    const uint8_t e = (b.c[i].type & 2) ? 1 : 0;
    evaluate(*s.a, s.t, b.c[i].psi, (uint8_t)(1u << e), r);
    if (takes(s, b, i, r[e])) {
      *out = r[e];
      return true;
    }
    if (r[e].violation <= kSliverCloseBam && i + 1 < b.n && close_by_a_hair(s, b, i, e, out))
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
    // A type change on a sampled search's word alone could be one the exact selector would
    // not make (a feasible sliver between samples): every piece between the boundaries is
    // solved at its middle, for the preferred types (a few ms on the AVR).
    ++fast_ik_stats().type_checks;
    Cand mids[kKeep];
    uint32_t near_miss;
    const uint8_t nm = feasible_midpoints(a, s.t, elbows_of(s.prefer), mids, kKeep, &near_miss);
    if (detail::aborted()) return false;  // solve_nearest_fast says Aborted
    for (uint8_t i = 0; i < nm; ++i) s.pref.offer(mids[i]);
    if (!s.pref.n && near_miss <= kSliverBam) {
      // A piece missed by a hair: it may be a sliver (joints on their limits to within 1e-4
      // rad) that binary angles cannot resolve. The float selector decides (slow, rare).
      IkRequest r = req;
      r.allowed = s.prefer;
      ++fast_ik_stats().exact_type_checks;
      *out = solve_nearest(arm, r, current);
      // Ok: the type is kept after all; Aborted: a stop request, nothing more.
      if (out->status == IkStatus::Ok || out->status == IkStatus::Aborted) return true;
    }
    if (!s.pref.n) {  // the type must change
      s.t.allowed = req.allowed;
      s.held_elbows = 0;  // solved for the preferred types only
      search(elbows_of(req.allowed), kGridPoints);
    }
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
