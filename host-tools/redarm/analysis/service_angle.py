"""The service angle at a point (thesis Fig. 2.10-2.11): link-3 orientations psi that reach it.

psi is reported as the joint sum theta1 + theta2 + theta3, which is continuous along every
connected piece of configurations (the raw orientation wraps at +-180 deg). The configurations
reaching a point lie on two curves, one per elbow, parameterised by psi; the curves meet where
theta2 = 0. Two pieces are connected when they share a configuration, so `continuous` says
whether the arm can sweep every reachable orientation without the tool leaving the point.
"""
import math
from dataclasses import dataclass, field

import numpy as np

from ..arm import ArmModel
from ..errors import InputError, UnreachableError
from ..kinematics import TYPE_NAMES, ik_at, psi_intervals
from ..geometry import as_squares, config_collides
from ..kinematics.core import arm_or_default
from .obstacle_events import collision_psi_events

TWO_PI = 2 * math.pi
SAME_Q_RAD = 1e-7


@dataclass
class Piece:
    """One connected piece of one type: psi sum from..to, its elbow and end configurations."""

    type: str
    elbow: int
    from_rad: float
    to_rad: float
    q_from: np.ndarray = field(repr=False)
    q_to: np.ndarray = field(repr=False)


@dataclass
class ServiceAngle:
    x_mm: float
    y_mm: float
    pieces: list  # [Piece], sorted by from_rad
    groups: list  # [[piece index, ...]]: the connected sets of configurations
    theta4_min_rad: float
    theta4_max_rad: float

    @property
    def continuous(self) -> bool:
        return len(self.groups) == 1

    def total_rad(self) -> float:
        """Measure of the union of the orientations (mod 2 pi), at most 2 pi."""
        return union_measure_mod_2pi([(p.from_rad, p.to_rad) for p in self.pieces])

    def tool_intervals(self) -> list:
        """Tool orientations phi = psi + theta4 per connected group: [(from, to, types)]."""
        out = []
        for group in self.groups:
            spans = sorted((self.pieces[i].from_rad + self.theta4_min_rad,
                            self.pieces[i].to_rad + self.theta4_max_rad, self.pieces[i].type) for i in group)
            for lo, hi, name in spans:
                if out and lo <= out[-1][1] and out[-1][3] is group:
                    out[-1] = (out[-1][0], max(out[-1][1], hi), out[-1][2] | {name}, group)
                else:
                    out.append((lo, hi, {name}, group))
        return [(lo, hi, sorted(names)) for lo, hi, names, _ in out]

    def tool_total_rad(self) -> float:
        return union_measure_mod_2pi([(lo, hi) for lo, hi, _ in self.tool_intervals()])


def union_measure_mod_2pi(spans) -> float:
    pieces = []
    for lo, hi in spans:
        if hi - lo >= TWO_PI:
            return TWO_PI
        start = lo % TWO_PI
        end = start + (hi - lo)
        pieces += [(start, min(end, TWO_PI))] + ([(0.0, end - TWO_PI)] if end > TWO_PI else [])
    total, cur_lo, cur_hi = 0.0, None, None
    for lo, hi in sorted(pieces):
        if cur_hi is None or lo > cur_hi:
            total += 0.0 if cur_hi is None else cur_hi - cur_lo
            cur_lo, cur_hi = lo, hi
        else:
            cur_hi = max(cur_hi, hi)
    return total + (0.0 if cur_hi is None else cur_hi - cur_lo)


def _config(wrist, psi, elbow, arm):
    q, _ = ik_at(wrist, np.array(psi), arm, reach_slack=1e-9)
    return q[elbow]


def service_angle(x_mm: float, y_mm: float, arm: ArmModel = None, obstacles=()) -> ServiceAngle:
    """The service angle at (x, y), the point where link 3 ends (the tool when l4 = 0).

    With obstacles, configurations whose links touch a square do not count (the collision
    boundaries are exact, see obstacle_events).
    """
    arm = arm_or_default(arm)
    squares = as_squares(obstacles)
    extra = reject = None
    if squares.shape[0]:
        def extra(w):
            return collision_psi_events(w, squares, arm)

        def reject(q):
            return config_collides(q, squares, arm)
    if not (math.isfinite(x_mm) and math.isfinite(y_mm)):
        raise InputError("X and Y must be finite numbers")
    wrist = np.array([float(x_mm), float(y_mm)])
    r = math.hypot(*wrist)
    l1, l2, l3, _ = arm.link_mm
    r_max = l1 + l2 + l3
    if r > r_max + 1e-9:
        raise UnreachableError(f"({x_mm:g}, {y_mm:g}) is {r:.1f} mm from the base; the arm reaches {r_max:g} mm")
    raw = []
    for t, elbow, lo, hi in psi_intervals(wrist, arm, extra_bounds=extra, reject=reject).arcs(0):
        q_mid = _config(wrist, 0.5 * (lo + hi), elbow, arm)
        shift = TWO_PI * round((float(q_mid[:3].sum()) - 0.5 * (lo + hi)) / TWO_PI)
        raw.append(Piece(TYPE_NAMES[t], elbow, lo + shift, hi + shift,
                         _config(wrist, lo, elbow, arm), _config(wrist, hi, elbow, arm)))
    if not raw:
        why = " without touching an obstacle" if squares.shape[0] else ""
        raise UnreachableError(f"no configuration within the joint limits reaches ({x_mm:g}, {y_mm:g}){why}")
    pieces = _merge_same_type(raw)
    return ServiceAngle(float(x_mm), float(y_mm), pieces, _groups(pieces),
                        float(arm.min_rad[3]), float(arm.max_rad[3]))


def _touch(a: Piece, b: Piece) -> bool:
    """Whether two pieces share a configuration (an end of one is an end of the other)."""
    return any(np.max(np.abs(qa[:3] - qb[:3])) < SAME_Q_RAD
               for qa in (a.q_from, a.q_to) for qb in (b.q_from, b.q_to))


def _merge_same_type(raw) -> list:
    """Pieces of one type on one elbow that continue each other (also across +-180 deg) become one."""
    raw = sorted(raw, key=lambda p: (p.type, p.elbow, p.from_rad))
    out = []
    for p in raw:
        prev = out[-1] if out else None
        if prev and (prev.type, prev.elbow) == (p.type, p.elbow) and abs(prev.to_rad - p.from_rad) < 1e-9 \
                and np.max(np.abs(prev.q_to - p.q_from)) < SAME_Q_RAD:
            out[-1] = Piece(p.type, p.elbow, prev.from_rad, p.to_rad, prev.q_from, p.q_to)
        elif not any(p.to_rad == p.from_rad and o.type == p.type and _touch(o, p) for o in out):
            out.append(p)
    return sorted(out, key=lambda p: (p.from_rad, p.type))


def _groups(pieces) -> list:
    parent = list(range(len(pieces)))

    def root(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i in range(len(pieces)):
        for j in range(i + 1, len(pieces)):
            if _touch(pieces[i], pieces[j]):
                parent[root(i)] = root(j)
    groups = {}
    for i in range(len(pieces)):
        groups.setdefault(root(i), []).append(i)
    return sorted(groups.values(), key=lambda g: pieces[g[0]].from_rad)
