"""Trajectory planner of thesis ch. 3 (phases 1-6): IK solutions per path point, least joint motion.

Phases 3-4: at each of the N path points, K link-3 orientations linspace(-pi, pi, K), both
elbows, limits kept, types classified (redarm.kinematics.ik_sampled). Phase 5: the layered
graph with edge weight sum |dtheta_i| over theta1..theta3 (eq. 3.1). Phase 6: the exact
minimum by dynamic programming layer to layer (each layer a numpy (n_prev, n_cur) matrix):
the same optimum Floyd-Warshall gives, in O(sum n_i n_(i+1)) instead of O(V^3).

`optimal(layers, time_weights(arm, stop_s))` minimises the estimated execution time instead
(moves at the joints' speed limits, a stop at each type change): what Fig. 3.18 compares.

Baselines: `greedy` (the thesis's: keep the starting type until impossible, then stop and
change) and `plan_max_changes(layers, 1)`, our honest reading of the "one solution change"
approach of Fig. 3.18: the least joint motion among plans with at most one type change.
"""
from dataclasses import dataclass, field

import numpy as np

from ..errors import UnreachableError
from ..kinematics import TYPE_NAMES, fk, ik_sampled


@dataclass
class Layers:
    """The vertices of the layered graph: per path point, its valid solutions."""

    xy: np.ndarray  # (N, 2) path points
    q: list  # per point, (n_i, 3) radians
    types: list  # per point, (n_i,) type index
    psi: list  # per point, (n_i,) link-3 orientation

    @property
    def total(self) -> int:
        return int(sum(len(t) for t in self.types))


def build_layers(xy, k_samples: int, arm) -> Layers:
    ik = ik_sampled(xy, k_samples, arm)  # q (N, K, 2, 4)
    qs, ts, ps = [], [], []
    psi = np.broadcast_to(ik.psi_rad[:, None], ik.valid.shape[1:])
    for i in range(len(xy)):
        ok = ik.valid[i]
        qs.append(ik.q[i][ok][:, :3])
        ts.append(ik.types[i][ok].astype(int))
        ps.append(psi[ok])
    empty = [i + 1 for i, t in enumerate(ts) if len(t) == 0]
    if empty:
        p = xy[empty[0] - 1]
        raise UnreachableError(f"path point {empty[0]} ({p[0]:.2f}, {p[1]:.2f}) mm has no solution "
                               f"within the joint limits ({len(empty)} such points)")
    return Layers(np.asarray(xy, dtype=float), qs, ts, ps)


def edge_weights(qa, qb) -> np.ndarray:
    """(na, nb) eq. 3.1: sum over theta1..theta3 of |dtheta| (joint by joint: a summed
    (na, nb, 3) array is several times slower for these small layers)."""
    w = np.abs(qa[:, None, 0] - qb[None, :, 0])
    for k in (1, 2):
        w += np.abs(qa[:, None, k] - qb[None, :, k])
    return w


# Ties are real, not rounding: a path symmetric about the x-axis has a mirror plan of equal
# cost with its changes mirrored (the thesis's arc: after 5 and 8, or after 7 and 10). Among
# equal costs we take the earliest changes, by a penalty far below any real difference
# (1e-3 rad and up) and far above float noise (1e-15).
TIE_RAD = 1e-9


def _tie(layers, i):
    """(n_prev, n_cur) penalty of a type change on the edge into layer i."""
    return TIE_RAD * i * (layers.types[i - 1][:, None] != layers.types[i][None, :])


@dataclass
class Plan:
    name: str
    index: np.ndarray  # (N,) chosen vertex per layer
    q: np.ndarray  # (N, 3)
    types: np.ndarray  # (N,)
    cost_rad: float
    type_changes: list = field(default_factory=list)  # 1-based last point before each change

    def type_names(self):
        return [TYPE_NAMES[t] for t in self.types]


def _plan(name, layers, index) -> Plan:
    q = np.stack([layers.q[i][j] for i, j in enumerate(index)])
    types = np.array([layers.types[i][j] for i, j in enumerate(index)])
    cost = float(np.abs(np.diff(q, axis=0)).sum())
    changes = [int(i) + 1 for i in np.flatnonzero(types[1:] != types[:-1])]
    return Plan(name, np.asarray(index), q, types, cost, changes)


def time_weights(arm, stop_s):
    """Edge weight = the synchronised move's duration (slowest joint at its speed limit), plus
    stop_s when the type changes: the estimate `execution.cumulative_time_s` makes."""
    speed = arm.max_speed_rad_s[:3]

    def weigh(qa, qb, ta, tb):
        move = (np.abs(qa[:, None, :] - qb[None, :, :]) / speed).max(axis=-1)
        return move + stop_s * (ta[:, None] != tb[None, :])
    return weigh


def optimal(layers: Layers, weigh=None, name="optimal") -> Plan:
    """Exact minimum over the layered graph (every start, every goal) of the summed edge
    weights: eq. 3.1's joint motion by default, or e.g. time_weights(arm, stop_s)."""
    cost = np.zeros(len(layers.types[0]))
    back = []
    for i in range(1, len(layers.q)):
        if weigh is None:
            w = edge_weights(layers.q[i - 1], layers.q[i])
        else:
            w = weigh(layers.q[i - 1], layers.q[i], layers.types[i - 1], layers.types[i])
        total = cost[:, None] + w + _tie(layers, i)
        arg = total.argmin(axis=0)
        cost = total[arg, np.arange(total.shape[1])]
        back.append(arg)
    return _plan(name, layers, _backtrack(int(cost.argmin()), back))


def _backtrack(last, back):
    index = [last]
    for arg in reversed(back):
        index.append(int(arg[index[-1]]))
    return index[::-1]


def plan_max_changes(layers: Layers, max_changes: int, name=None) -> Plan:
    """Least total joint motion among plans with at most `max_changes` type changes."""
    m = int(max_changes)
    cost = np.full((m + 1, len(layers.types[0])), np.inf)
    cost[0] = 0.0
    back = []  # per layer: (m+1, n_cur) of (prev index, prev change count)
    for i in range(1, len(layers.q)):
        w = edge_weights(layers.q[i - 1], layers.q[i]) + _tie(layers, i)
        change = layers.types[i - 1][:, None] != layers.types[i][None, :]
        stay = cost[:, :, None] + np.where(change, np.inf, w)  # (m+1, n_prev, n_cur)
        move = np.full_like(stay, np.inf)
        move[1:] = cost[:-1, :, None] + np.where(change, w, np.inf)
        both = np.stack([stay, move])  # (2, m+1, n_prev, n_cur)
        flat = both.transpose(1, 3, 0, 2).reshape(m + 1, w.shape[1], -1)
        arg = flat.argmin(axis=-1)
        cost = np.take_along_axis(flat, arg[..., None], -1)[..., 0]
        moved, prev = np.divmod(arg, w.shape[0])
        back.append((prev, np.arange(m + 1)[:, None] - moved))
    c, j = np.unravel_index(np.argmin(cost), cost.shape)
    if not np.isfinite(cost[c, j]):
        raise UnreachableError(f"no plan with at most {m} type change(s) follows this path")
    index = [int(j)]
    for prev, prev_c in reversed(back):
        j, c = int(prev[c, index[-1]]), int(prev_c[c, index[-1]])
        index.append(j)
    return _plan(name or f"max_{m}_changes", layers, index[::-1])


def greedy(layers: Layers, from_q=None) -> Plan:
    """The thesis's greedy approach: start from the solution of point 1 nearest `from_q`
    (the robot's current joints; default home, all zero), then at each point take the nearest
    solution of the current type; when that type is impossible, stop and change to the
    nearest solution of any type."""
    from_q = np.zeros(3) if from_q is None else np.asarray(from_q, dtype=float)[:3]
    j = int(np.abs(layers.q[0] - from_q).sum(axis=1).argmin())
    index = [j]
    for i in range(1, len(layers.q)):
        cur_q, cur_t = layers.q[i - 1][index[-1]], layers.types[i - 1][index[-1]]
        w = np.abs(layers.q[i] - cur_q).sum(axis=1)
        same = layers.types[i] == cur_t
        index.append(int(np.where(same, w, np.inf).argmin() if same.any() else w.argmin()))
    return _plan("greedy", layers, index)


def change_deviation_mm(layers: Layers, plan: Plan, arm, samples=32) -> list:
    """For each type change: how far the tool leaves the straight path segment while the
    joints move linearly between the two configurations (what the stop point costs)."""
    out = []
    t = np.linspace(0.0, 1.0, samples)[:, None]
    for i in plan.type_changes:
        qa, qb = plan.q[i - 1], plan.q[i]
        tool = fk((1 - t) * qa + t * qb, arm)[:, :2]
        a, b = layers.xy[i - 1], layers.xy[i]
        d = b - a
        s = np.clip(((tool - a) @ d) / max(float(d @ d), 1e-12), 0, 1)
        dev = np.linalg.norm(tool - (a + s[:, None] * d), axis=1).max()
        out.append({"after_point": i, "from": TYPE_NAMES[plan.types[i - 1]],
                    "to": TYPE_NAMES[plan.types[i]], "deviation_mm": round(float(dev), 3)})
    return out
