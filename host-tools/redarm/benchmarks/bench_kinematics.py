"""Kinematics benchmarks: numpy FK speed, IK round trip over random reachable targets, intervals."""
import time

import numpy as np

from ..arm import default_arm
from ..kinematics import (classify, fk, ik_at, ik_sampled, nearest, psi_intervals,
                          within_limits)
from . import benchmark, best_of, best_wall_and_cpu

ROUND_TRIP_TOL_MM = 1e-6


def _random_q(n, arm, seed=7):
    rng = np.random.default_rng(seed)
    return rng.uniform(arm.min_rad, arm.max_rad, (n, 4))


def _plain_numpy_fk(q, links):
    """The straightforward numpy FK, for comparison: cumsum, cos, sin, matrix product."""
    a = np.cumsum(q, axis=-1)
    return np.stack([np.cos(a) @ links, np.sin(a) @ links, a[:, 3]], axis=-1)


@benchmark("fk_numpy", "FK of 10^5 configurations in double (target < 5 ms)")
def fk_numpy(quick: bool) -> dict:
    arm = default_arm()
    n = 100_000
    q = _random_q(n, arm)
    fk(q, arm)
    ours, ours_cpu = best_wall_and_cpu(lambda: fk(q, arm), 10 if quick else 40)
    plain, plain_cpu = best_wall_and_cpu(lambda: _plain_numpy_fk(q, arm.link_mm), 5 if quick else 20)
    err = float(np.max(np.abs(fk(q, arm)[:, :2] - _plain_numpy_fk(q, arm.link_mm)[:, :2])))
    return {"configurations": n, "fk_ms": round(ours * 1e3, 3), "fk_cpu_ms": round(ours_cpu * 1e3, 3),
            "plain_numpy_ms": round(plain * 1e3, 3), "plain_numpy_cpu_ms": round(plain_cpu * 1e3, 3),
            "speedup_vs_plain": round(plain / ours, 2), "max_diff_vs_plain_mm": err,
            "target_ms": 5.0, "ok": min(ours, ours_cpu) * 1e3 < 5.0}


@benchmark("ik_round_trip", "closed-form and sampled IK over 10^5 random reachable targets")
def ik_round_trip(quick: bool) -> dict:
    arm = default_arm()
    n = 20_000 if quick else 100_000
    targets = fk(_random_q(n, arm, seed=11), arm)[:, :2]
    worst_mm, outside, type_mismatch, missing, solved = 0.0, 0, 0, 0, 0
    interval_s = 0.0
    for chunk in np.array_split(targets, max(1, n // 10_000)):
        t0 = time.perf_counter()
        sets = psi_intervals(chunk, arm)
        interval_s += time.perf_counter() - t0
        # one solution per target: the middle of its widest feasible arc
        length = np.nan_to_num(np.diff(sets.bounds, axis=1))[..., None] * (sets.arc_type >= 0)
        best = length.reshape(len(chunk), -1).argmax(axis=1)
        arc, elbow = np.divmod(best, 2)
        rows = np.arange(len(chunk))
        ok = length.reshape(len(chunk), -1)[rows, best] > 0
        missing += int(np.sum(~ok))
        psi = 0.5 * (sets.bounds[rows, arc] + sets.bounds[rows, arc + 1])
        q2, _ = ik_at(chunk, psi, arm)
        q = q2[rows, elbow][ok]
        solved += len(q)
        worst_mm = max(worst_mm, float(np.max(np.hypot(*(fk(q, arm)[:, :2] - chunk[ok]).T))))
        outside += int(np.sum(~within_limits(q, arm)))
        type_mismatch += int(np.sum(classify(q) != sets.arc_type[rows, arc, elbow][ok]))
    sampled = _sampled_round_trip(targets[: n // 10], arm)
    return {"targets": n, "solved": solved, "unsolved": missing,
            "max_error_mm": worst_mm, "outside_limits": outside, "type_mismatches": type_mismatch,
            "intervals_us_per_target": round(interval_s / n * 1e6, 3),
            **sampled, "target_error_mm": ROUND_TRIP_TOL_MM,
            "ok": missing == 0 and worst_mm < ROUND_TRIP_TOL_MM and outside == 0 and type_mismatch == 0
            and sampled["sampled_ok"]}


def _sampled_round_trip(targets, arm, k=36) -> dict:
    """Every sampled solution (K = 36) of each target: error, limits, and its psi inside the
    closed-form interval of its own type."""
    t0 = time.perf_counter()
    sol = ik_sampled(targets, k, arm)
    elapsed = time.perf_counter() - t0
    q = sol.q[sol.valid]
    which = np.nonzero(sol.valid)
    err = float(np.max(np.hypot(*(fk(q, arm)[:, :2] - targets[which[0]]).T))) if len(q) else 0.0
    sets = psi_intervals(targets, arm)
    psi = sol.psi_rad[which[1]]
    inside = np.zeros(len(q), dtype=bool)
    bounds = sets.bounds[which[0]]
    for arc in range(sets.arc_type.shape[1]):
        t = sets.arc_type[which[0], arc, which[2]]
        lo, hi = bounds[:, arc] - 1e-9, bounds[:, arc + 1] + 1e-9
        inside |= (t == classify(q)) & (psi >= lo) & (psi <= hi)
    return {"sampled_targets": len(targets), "sampled_k": k, "sampled_solutions": int(len(q)),
            "sampled_max_error_mm": err, "sampled_us_per_target": round(elapsed / len(targets) * 1e6, 3),
            "sampled_outside_intervals": int(np.sum(~inside)),
            "sampled_ok": err < ROUND_TRIP_TOL_MM and bool(np.all(inside)) and bool(np.all(within_limits(q, arm)))}


@benchmark("ik_nearest", "nearest-solution selection (least sum |dtheta|) for 10^4 targets")
def ik_nearest(quick: bool) -> dict:
    arm = default_arm()
    n = 2_000 if quick else 10_000
    q0 = _random_q(n, arm, seed=5)
    targets = fk(_random_q(n, arm, seed=6), arm)[:, :2]
    res = None

    def run():
        nonlocal res
        res = nearest(targets, q0, arm=arm)
    elapsed = best_of(run, 1)
    err = float(np.max(np.hypot(*(fk(res.q[res.found], arm)[:, :2] - targets[res.found]).T)))
    return {"targets": n, "found": int(res.found.sum()), "us_per_target": round(elapsed / n * 1e6, 3),
            "max_error_mm": err, "ok": bool(res.found.all()) and err < ROUND_TRIP_TOL_MM}


@benchmark("ik_sampled_360", "the thesis's sampled IK, K = 360, both elbows, for 10^3 targets at once")
def ik_sampled_360(quick: bool) -> dict:
    arm = default_arm()
    n = 200 if quick else 1000
    targets = fk(_random_q(n, arm, seed=3), arm)[:, :2]
    res = {}

    def run():
        res["sol"] = ik_sampled(targets, 360, arm)
    wall, cpu = best_wall_and_cpu(run, 3 if quick else 7)
    sol = res["sol"]
    q = sol.q[sol.valid]
    err = float(np.max(np.hypot(*(fk(q, arm)[:, :2] - targets[np.nonzero(sol.valid)[0]]).T)))
    return {"targets": n, "k": 360, "solutions": int(sol.valid.sum()),
            "us_per_target": round(wall / n * 1e6, 3), "cpu_us_per_target": round(cpu / n * 1e6, 3),
            "max_error_mm": err, "ok": err < ROUND_TRIP_TOL_MM and bool(within_limits(q, arm).all())}
