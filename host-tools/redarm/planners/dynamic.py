"""Dynamic-obstacle replanner (thesis ch. 3 "dynamic obstacles", Webots experiment of ch. 4).

The workspace is a grid of cells (`resolution_mm`); each cell centre gets its sampled IK
solutions (K link-3 orientations, both elbows, limits kept) as graph vertices, and the
desired trajectory's configurations are vertices too. Edges join vertices of the same or
8-adjacent cells whose joint motion sum |dtheta| is at most `threshold_rad`, and consecutive
trajectory points. An obstacle (axis-aligned square) grown by a margin (`clearance_mm` plus
`reaction_time_s` times its measured speed: how far it can come before the arm reacts)
blocks every vertex whose links touch it, hence its cells and edges. When the next move is
unsafe, BFS runs from the current vertex to the first safe trajectory point ahead (the next,
then the one after, ...); the path's motions are checked lazily (collision.motion_free) and
any blocked edge is removed before BFS runs again. The arm returns to the trajectory as soon
as a point ahead is free.

API (all lengths mm, angles rad, times s)::

    planner = DynamicPlanner(trajectory_q, arm, resolution_mm=10, samples=24,
                             threshold_rad=0.5, reaction_time_s=0.2, clearance_mm=5)
    planner.update_obstacles([(cx, cy, side), ...], now_s=t)   # every camera frame
    step = planner.step()          # the next configuration to command (a Step), or None at the goal
    step.q, step.replanned, step.replan_s, step.on_trajectory
    planner.replan()               # force a BFS from the current vertex; returns a Replan
    planner.replans                # every Replan so far (time taken, path, target point)
    planner.at_goal                # True once the last trajectory point is reached
    planner.current_q              # where the planner believes the arm is (rad)

The planner assumes each Step is executed before the next call (one graph edge per call, at
most threshold_rad of joint motion); a caller that streams to a robot sends step.q each time.
"""
import time
from dataclasses import dataclass, field

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import breadth_first_order

from ..errors import InputError
from ..kinematics import fk, ik_sampled, joint_points
from .collision import as_squares, link_clearance_mm, motion_free, sweep_bound_mm

HALF_NEIGHBOURS = ((0, 0), (1, -1), (1, 0), (1, 1), (0, 1))


@dataclass
class Replan:
    at_s: float
    from_vertex: int
    target_point: int  # 0-based index of the trajectory point rejoined (-1: none reachable)
    path: list  # vertex ids, current first
    time_s: float


@dataclass
class Step:
    q: np.ndarray
    vertex: int
    on_trajectory: bool
    replanned: bool = False
    replan_s: float = 0.0
    waiting: bool = False


@dataclass
class _Graph:
    q: np.ndarray  # (V, 3)
    cell: np.ndarray  # (V, 2) int cell coordinates
    indptr: np.ndarray
    indices: np.ndarray
    traj: np.ndarray  # vertex ids of the trajectory points
    box: np.ndarray = field(default=None)  # (V, 4) links' bounding boxes


def _cell_pairs(sa, na, sb, nb):
    """All (i, j) with i in [sa, sa + na), j in [sb, sb + nb), for many blocks at once."""
    size = na * nb
    block = np.repeat(np.arange(len(sa)), size)
    within = np.arange(int(size.sum())) - np.repeat(np.cumsum(size) - size, size)
    return sa[block] + within // nb[block], sb[block] + within % nb[block]


class DynamicPlanner:
    def __init__(self, trajectory_q, arm, resolution_mm=10.0, samples=24, threshold_rad=0.5,
                 reaction_time_s=0.2, clearance_mm=5.0, lookahead=3):
        traj = np.asarray(trajectory_q, dtype=float)
        if traj.ndim != 2 or traj.shape[1] < 3 or len(traj) < 2 or not np.all(np.isfinite(traj)):
            raise InputError("the desired trajectory needs at least 2 finite configurations")
        for name, v in (("resolution", resolution_mm), ("threshold", threshold_rad)):
            if not (np.isfinite(v) and v > 0):
                raise InputError(f"{name} must be a finite number > 0")
        if resolution_mm < 2.0:
            raise InputError("resolution below 2 mm makes a graph of millions of vertices; use >= 2")
        if int(samples) != samples or not 2 <= samples <= 360:
            raise InputError("samples per cell must be an integer from 2 to 360")
        if not (np.isfinite(reaction_time_s) and reaction_time_s >= 0 and np.isfinite(clearance_mm)):
            raise InputError("reaction time and clearance must be finite numbers >= 0")
        t0 = time.perf_counter()
        self.lookahead = max(0, int(lookahead))
        self.arm, self.res = arm, float(resolution_mm)
        self.threshold, self.reaction_s, self.clearance = float(threshold_rad), float(reaction_time_s), float(clearance_mm)
        self.g = self._build(traj[:, :3], int(samples))
        self.build_s = time.perf_counter() - t0
        self.sink = len(self.g.q)  # blocked neighbours are redirected here: a vertex with no edges
        self.blocked = np.zeros(len(self.g.q) + 1, dtype=bool)
        self._indices = self.g.indices.copy()
        self._ones = np.ones(len(self._indices))
        src = np.repeat(np.arange(len(self.g.indptr) - 1), np.diff(self.g.indptr))
        self._src = src
        # the position of each entry's reverse (v -> u) in the CSR arrays
        order = np.lexsort((src, self.g.indices))  # entries sorted by (dst, src) = reverse of (src, dst)
        self._twin = np.empty(len(src), dtype=np.int64)
        self._twin[order] = np.arange(len(src))
        self._bound = sweep_bound_mm(self.g.q[self.g.indices] - self.g.q[src], arm)  # (E, L) per CSR entry
        self._canon = np.flatnonzero(src < self.g.indices)  # one CSR entry per undirected edge
        self._bound_edge_mm = self._bound[self._canon].max(1) if len(self._canon) else np.zeros(0)
        self._clr = np.full((len(self.g.q) + 1, self._bound.shape[1]), np.inf)
        self.obstacles, self.grown = np.zeros((0, 3)), np.zeros((0, 3))
        self._last_obstacles, self._last_t = None, None
        self.current, self.progress = int(self.g.traj[0]), 0
        self.plan, self.replans, self.now_s = [], [], 0.0
        self._version, self._planned_version = 0, -1  # obstacle updates seen / at the last replan

    # ---- graph -------------------------------------------------------------------------
    def _build(self, traj, samples):
        reach = self.arm.reach_mm
        k = int(np.ceil(reach / self.res))
        ax = np.arange(-k, k + 1)
        ci, cj = np.meshgrid(ax, ax, indexing="ij")
        centres = np.stack([ci, cj], -1).reshape(-1, 2) * self.res
        inside = np.hypot(*centres.T) <= reach
        cells = np.stack([ci, cj], -1).reshape(-1, 2)[inside]
        ik = ik_sampled(centres[inside], samples, self.arm)
        ok = ik.valid.reshape(len(cells), -1)
        q = ik.q[..., :3].reshape(len(cells), -1, 3)[ok]  # vertices grouped by cell, in cell order
        count = ok.sum(1)
        start = np.cumsum(count) - count
        vcell = np.repeat(cells, count, axis=0)
        lookup = {tuple(c): i for i, c in enumerate(cells) if count[i]}
        us, vs = [], []
        for dx, dy in HALF_NEIGHBOURS:
            a = np.array([i for i in lookup.values() if (cells[i][0] + dx, cells[i][1] + dy) in lookup], dtype=int)
            b = np.array([lookup[(cells[i][0] + dx, cells[i][1] + dy)] for i in a], dtype=int)
            i, j = _cell_pairs(start[a], count[a], start[b], count[b])
            ok_ij = np.abs(q[i] - q[j]).sum(1) <= self.threshold
            if (dx, dy) == (0, 0):
                ok_ij &= i < j
            us.append(i[ok_ij]), vs.append(j[ok_ij])
        # the trajectory's own configurations, tied to the grid near their tool points
        n_grid = len(q)
        tcell = np.rint(fk(traj, self.arm)[:, :2] / self.res).astype(int)
        tid = n_grid + np.arange(len(traj))
        for t, (c, qt) in enumerate(zip(tcell, traj)):
            near = np.flatnonzero((np.abs(vcell - c) <= 1).all(1))
            near = near[np.abs(q[near] - qt).sum(1) <= 2 * self.threshold]  # off-grid: a wider tie
            us.append(np.full(len(near), tid[t])), vs.append(near)
        us.append(tid[:-1]), vs.append(tid[1:])
        u, v = np.concatenate(us), np.concatenate(vs)
        q_all = np.concatenate([q, traj])
        V = len(q_all)
        m = csr_matrix((np.ones(2 * len(u)), (np.concatenate([u, v]), np.concatenate([v, u]))), shape=(V + 1, V + 1))
        m.sum_duplicates()
        pts = joint_points(q_all, self.arm)
        box = np.concatenate([pts.min(1), pts.max(1)], axis=1)  # x0, y0, x1, y1
        return _Graph(q_all, np.concatenate([vcell, tcell]), m.indptr.astype(np.int32),
                      m.indices.astype(np.int32), tid, box)

    @property
    def vertices(self) -> int:
        return len(self.g.q)

    @property
    def edges(self) -> int:
        return len(self.g.indices) // 2

    @property
    def current_q(self) -> np.ndarray:
        """The configuration (rad, theta1..theta3) the planner believes the arm is at."""
        return self.g.q[self.current]

    @property
    def at_goal(self) -> bool:
        return self.current == int(self.g.traj[-1])

    # ---- obstacles ---------------------------------------------------------------------
    def margin_mm(self, speed_mm_s=0.0) -> float:
        return self.clearance + self.reaction_s * speed_mm_s

    def update_obstacles(self, obstacles, now_s=None) -> dict:
        """Replace the obstacle set; block what their grown footprints touch. Speeds come
        from the previous update (nearest obstacle), so call it once per camera frame."""
        t0 = time.perf_counter()
        sq = as_squares(obstacles)
        speed = np.zeros(len(sq))
        if now_s is not None and self._last_t is not None and now_s > self._last_t and len(self._last_obstacles):
            d = np.hypot(*(sq[:, None, :2] - self._last_obstacles[None, :, :2]).transpose(2, 0, 1))
            speed = d.min(1) / (now_s - self._last_t)
        if now_s is not None:
            self.now_s = float(now_s)
            self._last_t = float(now_s)
        self._last_obstacles = sq
        grown = sq.copy()
        grown[:, 2] += 2 * np.array([self.margin_mm(s) for s in speed])
        self.obstacles, self.grown = sq, grown
        V = len(self.g.q)
        clr = np.full((V + 1, self._bound.shape[1]), np.inf)
        indices = self.g.indices.copy()
        dropped = 0
        if len(grown):
            # 1. a lower bound for every vertex: its links' bounding box to the nearest square
            b, lo, hi = self.g.box, grown[:, :2] - grown[:, 2:] / 2, grown[:, :2] + grown[:, 2:] / 2
            gap = np.maximum(np.maximum(lo[None] - b[:, None, 2:], b[:, None, :2] - hi[None]), 0.0)
            clr[:V] = np.hypot(gap[..., 0], gap[..., 1]).min(1)[:, None]
            # 2. motions the bounds cannot certify (one entry per edge); exact clearances at their ends
            a, c = self._src[self._canon], self.g.indices[self._canon]
            unsure = clr[a, 0] + clr[c, 0] <= self._bound_edge_mm
            ends = np.unique(np.concatenate([a[unsure], c[unsure], np.flatnonzero(clr[:V, 0] == 0)]))
            clr[ends] = link_clearance_mm(self.g.q[ends], grown, self.arm)
            blocked = (clr == 0).any(1)
            # 3. every pointer to a blocked vertex is the twin of an entry of its own row, which
            # stays: a blocked vertex's row is only used to escape from it
            rows = np.flatnonzero(blocked[:V])
            ptr = self.g.indptr
            size = ptr[rows + 1] - ptr[rows]
            ent = np.repeat(ptr[rows] - np.cumsum(size) + size, size) + np.arange(int(size.sum()))
            indices[self._twin[ent]] = self.sink
            # 4. the remaining uncertain motions between free vertices: bisected
            e = self._canon[unsure]
            a, c = self._src[e], self.g.indices[e]
            keep = ~blocked[a] & ~blocked[c] & (clr[a] + clr[c] <= self._bound[e]).any(1)
            e, a, c = e[keep], a[keep], c[keep]
            if len(e):
                bad = e[~motion_free(self.g.q[a], self.g.q[c], grown, self.arm, clr[a], clr[c], max_depth=5)]
                indices[bad] = self.sink
                indices[self._twin[bad]] = self.sink
                dropped = len(bad)
        else:
            blocked = np.zeros(V + 1, dtype=bool)
        self._clr = clr
        self.blocked = blocked
        self._version += 1
        self._indices = indices
        return {"blocked_vertices": int(blocked.sum()), "blocked_motions": dropped,
                "time_s": time.perf_counter() - t0}

    def blocked_points(self) -> np.ndarray:
        """Indices of the trajectory points whose configuration is blocked now."""
        return np.flatnonzero(self.blocked[self.g.traj])

    def _safe_points(self) -> np.ndarray:
        """(M,) trajectory points free now together with the `lookahead` points after them:
        rejoining just before a blocked stretch would only start another detour."""
        free = ~self.blocked[self.g.traj]
        safe = free.copy()
        for k in range(1, self.lookahead + 1):
            safe[:-k] &= free[k:]
        return safe

    def _motion_ok(self, a, b) -> bool:
        """Is a -> b an edge still usable (neither end blocked, its sweep checked in update)?"""
        row = self._indices[self.g.indptr[a]:self.g.indptr[a + 1]]
        return bool(np.any(row == b))

    # ---- planning ----------------------------------------------------------------------
    def replan(self) -> Replan:
        """BFS from the current vertex to the first safe trajectory point ahead (every usable
        edge was certified collision-free in update_obstacles, so the path needs no check)."""
        t0 = time.perf_counter()
        V = len(self.g.q) + 1
        graph = csr_matrix((self._ones, self._indices, self.g.indptr), shape=(V, V))
        _, pred = breadth_first_order(graph, self.current, directed=True, return_predecessors=True)
        ahead = np.arange(self.progress + 1, len(self.g.traj))
        reached = ahead[(pred[self.g.traj[ahead]] >= 0) & self._safe_points()[ahead]]
        target, goal = -1, None
        if len(reached):
            target = int(reached[0])
            goal = int(self.g.traj[target])
        elif self.blocked[self.current]:  # the obstacle is coming at the arm: step out of its way
            order = np.flatnonzero(pred[:-1] >= 0)
            if len(order):
                goal = int(order[np.argmin(np.abs(self.g.q[order] - self.g.q[self.current]).sum(1))])
        path = []
        if goal is not None:
            path = [goal]
            while path[-1] != self.current:
                path.append(int(pred[path[-1]]))
            path.reverse()
            if self.blocked[self.current] and len(path) > 1:  # leaving the margin: the first move must miss the obstacle itself
                if not motion_free(self.g.q[path[0]], self.g.q[path[1]], self.obstacles, self.arm)[0]:
                    path, target = [], -1
        self._planned_version = self._version
        r = Replan(self.now_s, self.current, target, path, time.perf_counter() - t0)
        self.replans.append(r)
        self.plan = path[1:]
        return r

    def step(self):
        """Advance one vertex: along the trajectory when the next move is safe, else along a
        replanned detour; holds still (waiting) when nothing is reachable. None at the goal."""
        if self.at_goal:
            return None
        traj = self.g.traj
        on_traj = self.current == traj[self.progress]
        replanned, replan_s = False, 0.0
        if on_traj and not self.plan:
            nxt = int(traj[self.progress + 1])
            if not self.blocked[nxt] and self._motion_ok(self.current, nxt):
                self.plan = [nxt]
        if not self.plan or self.blocked[self.plan[0]] or not self._motion_ok(self.current, self.plan[0]) \
                or (not on_traj and self._earlier_free()):
            r = self.replan()
            replanned, replan_s = True, r.time_s
        if not self.plan:
            return Step(self.g.q[self.current], self.current, on_traj, replanned, replan_s, waiting=True)
        self.current = self.plan.pop(0)
        where = np.flatnonzero(traj == self.current)
        if len(where):
            self.progress = int(where[0])
        return Step(self.g.q[self.current], self.current, len(where) > 0, replanned, replan_s)

    def _earlier_free(self) -> bool:
        """On a detour: does a trajectory point come free before the one the plan rejoins?"""
        if not self.plan or not self.replans or self.replans[-1].target_point < 0 \
                or self._planned_version == self._version:
            return False
        target = self.replans[-1].target_point
        between = self.g.traj[self.progress + 1:target]
        return bool(len(between)) and not self.blocked[between].all()
