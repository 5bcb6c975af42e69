"""Closed-form feasible intervals of the link-3 orientation psi per solution type, vectorised.

Along psi the end of link 2 runs on the circle of radius l3 around the wrist target. Every psi
where feasibility or type can change is an intersection of that circle with another one:
  - theta2 = a (reach circles a = 0, pi; theta2's limits): |W| = sqrt(l1^2 + l2^2 + 2 l1 l2 cos a);
  - theta1 = b (limits, 0, pi): W on the circle of radius l2 around the elbow l1 (cos b, sin b);
  - theta3 = c (limits, 0, pi): the elbow E on circle(O, l1) at distance
    sqrt(l2^2 + l3^2 + 2 l2 l3 cos c) from the target, then W on circle(E, l2).
Between consecutive boundaries nothing changes, so one test at each arc's midpoint decides it
(the same method as the C++ feasible_psi). Intervals are closed, in [-pi, pi], split at +-pi.
"""
from dataclasses import dataclass

import numpy as np

from ..arm import ArmModel
from .circles import intersect, psi_of_wrist
from .core import LIMIT_SLACK_RAD, TYPE_NAMES, arm_or_default, check_xy, classify
from .ik import ik_at, wrist_target

ARC_EPS_RAD = 1e-12  # boundaries closer than this are one boundary
POINT_SLACK = 1e-9  # slack (rad, and on cos theta2) when testing an isolated boundary point


def _unique(values):
    out = []
    for v in values:
        if all(abs(v - u) > 1e-15 for u in out):
            out.append(float(v))
    return out


def boundary_psi(wrist, arm: ArmModel) -> np.ndarray:
    """Every candidate boundary psi (..., M) for wrist targets (..., 2), NaN where none."""
    l1, l2, l3, _ = (float(v) for v in arm.link_mm)
    lo, hi = arm.min_rad, arm.max_rad
    origin = np.zeros(2)
    cands = []
    for a in _unique([0.0, np.pi, lo[1], hi[1]]):
        r = np.sqrt(max(l1 * l1 + l2 * l2 + 2 * l1 * l2 * np.cos(a), 0.0))
        pts, ok = intersect(origin, r, wrist, l3)
        cands.append(psi_of_wrist(wrist, pts, ok))
    for b in _unique([0.0, np.pi, lo[0], hi[0]]):
        elbow = l1 * np.array([np.cos(b), np.sin(b)])
        pts, ok = intersect(elbow, l2, wrist, l3)
        cands.append(psi_of_wrist(wrist, pts, ok))
    for c in _unique([0.0, np.pi, lo[2], hi[2]]):
        rho = np.sqrt(max(l2 * l2 + l3 * l3 + 2 * l2 * l3 * np.cos(c), 0.0))
        e_pts, e_ok = intersect(origin, l1, wrist, rho)
        # With theta3 = c, link 2 leaves the elbow at beta = atan2(l3 sin c, l2 + l3 cos c)
        # from the elbow-to-target line. Taken directly, not as a second circle cut: at c = 0
        # those circles only touch and the cut would lose half the digits.
        beta = np.arctan2(l3 * np.sin(c), l2 + l3 * np.cos(c))
        to_target = wrist[..., None, :] - e_pts
        alpha = np.arctan2(to_target[..., 1], to_target[..., 0]) - beta
        w_pts = e_pts + l2 * np.stack([np.cos(alpha), np.sin(alpha)], axis=-1)
        cands.append(psi_of_wrist(wrist, w_pts, e_ok & (rho > 0)))
    return np.concatenate(cands, axis=-1)


def _covered(piece, pieces) -> bool:
    """A zero-length piece inside another piece (also across +-pi): where the elbows meet at
    theta2 = 0 both report the same configuration."""
    lo, hi = piece
    if hi > lo:
        return False
    for other in pieces:
        if other[1] > other[0] and any(other[0] <= lo + s <= other[1] for s in (0.0, -2 * np.pi, 2 * np.pi)):
            return True
    return False


def _limits_ok(q, arm, slack):
    q3 = q[..., :3]
    return np.all((q3 >= arm.min_rad[:3] - slack) & (q3 <= arm.max_rad[:3] + slack), axis=-1)


@dataclass
class PsiSets:
    """Feasible psi per type for a batch of targets (leading shape `shape`, flattened to N).

    bounds (N, B): sorted boundaries in [-pi, pi], NaN-padded; arc_type (N, B-1, 2): the type
    of each elbow on the arc between consecutive bounds, -1 when infeasible; point_type
    (N, B, 2): the type at a boundary that is feasible while both its arcs are not, else -1.
    """

    shape: tuple
    bounds: np.ndarray
    arc_type: np.ndarray
    point_type: np.ndarray

    def type_mask(self, include_points: bool = True) -> np.ndarray:
        """Bit mask (1 << type) of the types that reach each target, shape `shape`.

        include_points=False counts only arcs of positive length: a type that exists at one
        isolated configuration (a target exactly on a limit curve) is a measure-zero artefact
        for maps of the workspace.
        """
        bits = np.zeros(self.bounds.shape[0], dtype=np.int16)
        for t in range(4):
            has = np.any(self.arc_type == t, axis=(1, 2))
            if include_points:
                has |= np.any(self.point_type == t, axis=(1, 2))
            bits |= has.astype(np.int16) << t
        return bits.reshape(self.shape)

    def measure_rad(self) -> np.ndarray:
        """(shape..., 4) total psi measure of each type."""
        length = np.nan_to_num(np.diff(self.bounds, axis=1))
        out = np.stack([((self.arc_type == t) * length[..., None]).sum(axis=(1, 2)) for t in range(4)], -1)
        return out.reshape(self.shape + (4,))

    def arcs(self, index: int):
        """Merged pieces of one target: a list of (type, elbow, from_rad, to_rad), by elbow then psi."""
        b = self.bounds[index]
        count = int(np.sum(np.isfinite(b)))
        out = []
        for elbow in range(2):
            for i in range(count):
                pt = int(self.point_type[index, i, elbow])
                wrapped = i == count - 1 and self.point_type[index, 0, elbow] >= 0  # +pi is -pi
                if pt >= 0 and not wrapped:
                    out.append((pt, elbow, b[i], b[i]))
                t = int(self.arc_type[index, i, elbow]) if i < count - 1 else -1
                if t < 0:
                    continue
                if out and out[-1][:2] == (t, elbow) and out[-1][3] == b[i]:
                    out[-1] = (t, elbow, out[-1][2], b[i + 1])
                else:
                    out.append((t, elbow, b[i], b[i + 1]))
        return out

    def intervals(self, index: int = 0) -> dict:
        """{"RR": [(from_rad, to_rad), ...], ...} for one target, each list sorted by psi."""
        out = {name: [] for name in TYPE_NAMES}
        for t, _, lo, hi in self.arcs(index):
            out[TYPE_NAMES[t]].append((float(lo), float(hi)))
        for name, pieces in out.items():
            out[name] = sorted(p for p in set(pieces) if not _covered(p, pieces))
        return out


def sorted_bounds(cands) -> np.ndarray:
    """(N, B): candidates (N, M) in [-pi, pi] with -pi and pi added, sorted, near-duplicates
    dropped, NaN-padded to the widest row."""
    n = cands.shape[0]
    cands = np.where(np.isfinite(cands), np.clip(cands, -np.pi, np.pi), np.nan)
    ends = np.broadcast_to(np.array([-np.pi, np.pi]), (n, 2))
    bounds = np.sort(np.concatenate([ends, cands], axis=1), axis=1)
    dup = np.diff(bounds, axis=1) <= ARC_EPS_RAD
    bounds[:, 1:][dup] = np.nan
    bounds = np.sort(bounds, axis=1)
    width = int(np.max(np.sum(np.isfinite(bounds), axis=1))) if n else 2
    return bounds[:, :width]


def psi_intervals(xy, arm: ArmModel = None, phi_rad=None, extra_bounds=None, reject=None) -> PsiSets:
    """Closed-form feasible psi sets (theta1..theta3 within limits) for targets xy (..., 2).

    extra_bounds(wrist (N, 2)) -> (N, M) more boundaries and reject(q (..., 4)) -> bool (...)
    more conditions, e.g. collision events and a collision test (redarm.analysis.service_angle
    uses them for obstacles): every psi where reject can change must be among the bounds.
    """
    arm = arm_or_default(arm)
    xy = check_xy(xy)
    shape = xy.shape[:-1]
    wrist = wrist_target(xy, arm, phi_rad).reshape(-1, 2)
    blocks = [_psi_block(wrist[i:i + BLOCK], arm, extra_bounds, reject) for i in range(0, len(wrist), BLOCK)]
    if not blocks:
        return PsiSets(shape, np.full((0, 2), np.nan), np.full((0, 1, 2), -1, np.int8), np.full((0, 2, 2), -1, np.int8))
    width = max(b[0].shape[1] for b in blocks)

    def pad(a, fill, target):
        extra = target - a.shape[1]
        return a if extra == 0 else np.concatenate([a, np.full((a.shape[0], extra) + a.shape[2:], fill, a.dtype)], 1)

    bounds = np.concatenate([pad(b[0], np.nan, width) for b in blocks])
    arc_type = np.concatenate([pad(b[1], -1, width - 1) for b in blocks])
    point_type = np.concatenate([pad(b[2], -1, width) for b in blocks])
    return PsiSets(shape=shape, bounds=bounds, arc_type=arc_type, point_type=point_type)


BLOCK = 2048  # targets per block: keeps the (targets, arcs, elbows, joints) temporaries small


def _psi_block(wrist, arm, extra_bounds, reject):
    n = wrist.shape[0]
    cands = boundary_psi(wrist, arm)
    if extra_bounds is not None:
        cands = np.concatenate([cands, np.asarray(extra_bounds(wrist), dtype=float).reshape(n, -1)], axis=1)
    bounds = sorted_bounds(cands)
    w = wrist[:, None, :]

    mids = 0.5 * (bounds[:, :-1] + bounds[:, 1:])
    arc_ok = np.isfinite(mids)
    q, possible = ik_at(w, np.where(arc_ok, mids, 0.0), arm)
    feasible = possible & _limits_ok(q, arm, LIMIT_SLACK_RAD) & arc_ok[..., None]
    if reject is not None:
        feasible &= ~reject(q)
    arc_type = np.where(feasible, classify(q), -1).astype(np.int8)

    pt_ok = np.isfinite(bounds)
    qb, possible_b = ik_at(w, np.where(pt_ok, bounds, 0.0), arm, reach_slack=POINT_SLACK)
    feas_b = possible_b & _limits_ok(qb, arm, POINT_SLACK) & pt_ok[..., None]
    if reject is not None:
        feas_b &= ~reject(qb)
    # Neighbours wrap around: the arc before -pi is the last one, the arc after +pi the first.
    count = np.sum(pt_ok, axis=1)
    last_arc = np.take_along_axis(arc_type, (count - 2)[:, None, None], axis=1)
    pad = np.full((n, 1, 2), -1, dtype=np.int8)
    left = np.concatenate([last_arc, arc_type], axis=1)
    right = np.concatenate([arc_type, pad], axis=1)
    right[np.arange(n), count - 1] = arc_type[:, 0]
    isolated = feas_b & (left < 0) & (right < 0)
    point_type = np.where(isolated, classify(qb), -1).astype(np.int8)
    return bounds, arc_type, point_type
