"""Static-obstacle point-to-point planner (thesis ch. 3 and the experiment of ch. 4): a
configuration graph built once, queried by BFS many times.

Build: theta1..theta3 each linspace over its limits (both ends); configurations whose links
touch an obstacle removed; an undirected edge u-v when |xy_u - xy_v| < alpha, |q_u - q_v| <
beta (both Euclidean), the joint-space line u -> v is collision-free (certified, see
collision.motion_free) and the two tool points share a square cell of side a (cells aligned
at the origin) or the two configurations share a type.

Why it is fast: the configurations lie on a lattice, so every pair closer than beta in joint
space is one of a fixed set of lattice offsets; the candidates are whole-array slices, one per
offset, never a pairwise search. Connected components are computed once, so "unreachable" is
an array lookup; BFS (scipy's, in C) runs from the goal and its tree is cached per goal
vertex (the graph is undirected, so one tree answers every start).
"""
import time
from dataclasses import dataclass

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import breadth_first_order, connected_components

from ..errors import InputError
from ..kinematics import classify, fk
from .collision import arm_hits, as_squares, link_clearance_mm, motion_free, sweep_bound_mm


MAX_JOINT_SAMPLES = 40  # 64,000 configurations; 30 (27,000) is the benchmarked scale


@dataclass(frozen=True)
class P2PParams:
    joint_samples: int = 10
    alpha_mm: float = 50.0
    beta_rad: float = 0.8
    cell_mm: float = 10.0
    snap_tol_mm: float = None  # None: the cell side (see StaticGraph.snap)

    def check(self):
        if int(self.joint_samples) != self.joint_samples or not 2 <= self.joint_samples <= MAX_JOINT_SAMPLES:
            raise InputError(f"--joint-samples must be an integer from 2 to {MAX_JOINT_SAMPLES} "
                             "(the graph grows with its cube times the neighbours within beta)")
        for name in ("alpha_mm", "beta_rad", "cell_mm"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise InputError(f"{name.split('_')[0]} must be a finite number > 0")


def _lattice_offsets(steps_rad, beta_rad):
    """Half of the nonzero integer offsets (lexicographically positive) with norm < beta."""
    r = np.floor(beta_rad / steps_rad).astype(int)
    axes = [np.arange(-k, k + 1) for k in r]
    d = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
    norm = np.sqrt(((d * steps_rad) ** 2).sum(1))
    first = np.argmax(d != 0, axis=1)
    positive = d[np.arange(len(d)), first] > 0
    return d[(norm < beta_rad) & positive]


class StaticGraph:
    """The configuration graph of one scene; `query(start_xy, goal_xy)` answers by BFS."""

    def __init__(self, obstacles, arm, params: P2PParams = P2PParams()):
        params.check()
        t0 = time.perf_counter()
        self.arm, self.params = arm, params
        self.obstacles = as_squares(obstacles)
        n = int(params.joint_samples)
        lo, hi = arm.min_rad[:3], arm.max_rad[:3]
        axes = [np.linspace(lo[j], hi[j], n) for j in range(3)]
        lattice = np.stack(np.meshgrid(*axes, indexing="ij"), -1)  # (n, n, n, 3)
        kept = ~arm_hits(lattice, self.obstacles, arm)
        self.configurations = n ** 3
        ids = np.full(kept.shape, -1)
        ids[kept] = np.arange(int(kept.sum()))
        self.q = lattice[kept]  # (V, 3)
        self.xy = fk(self.q, arm)[:, :2]
        self.types = classify(self.q)
        self._x, self._y = self.xy[:, 0].copy(), self.xy[:, 1].copy()
        steps = (hi - lo) / (n - 1)
        u, v = self._edges(lattice, kept, ids, steps)
        self.edges = np.stack([u, v], axis=1)
        V = len(self.q)
        rows, cols = np.concatenate([u, v]), np.concatenate([v, u])
        order = np.argsort(rows)  # CSR by hand: rows grouped (any order inside), no duplicates to sum
        indptr = np.zeros(V + 1, dtype=np.int32)
        np.cumsum(np.bincount(rows, minlength=V), out=indptr[1:])
        m = csr_matrix((np.ones(len(rows)), cols[order].astype(np.int32), indptr), shape=(V, V))
        self.csr = m  # symmetric, float64 / int32: what csgraph takes without converting
        # symmetric, so strong components are the components (and need no transpose)
        self.n_components, self.component = connected_components(m, directed=True, connection="strong")
        self.build_s = time.perf_counter() - t0
        self._trees = {}

    def _edges(self, lattice, kept, ids, steps):
        """Every rule-abiding pair: per lattice offset, one shifted comparison of flat arrays."""
        p, n = self.params, lattice.shape[0]
        kept_f, ids_f = kept.ravel(), ids.ravel()
        gx, gy = np.zeros(kept_f.shape), np.zeros(kept_f.shape)
        gx[kept_f], gy[kept_f] = self._x, self._y
        cell = np.floor(gx / p.cell_mm) * 1e6 + np.floor(gy / p.cell_mm)  # one key per cell
        types = classify(lattice).ravel()
        idx = np.indices(kept.shape).reshape(3, -1)
        offsets = _lattice_offsets(steps, p.beta_rad)
        # kept and staying inside the lattice along the fast axes (axis 0 cannot wrap), per (d1, d2)
        inside = {}
        for d1, d2 in {(int(o[1]), int(o[2])) for o in offsets}:
            inside[d1, d2] = kept_f & (idx[1] + d1 >= 0) & (idx[1] + d1 < n) & (idx[2] + d2 >= 0) & (idx[2] + d2 < n)
        has_obstacles = len(self.obstacles) > 0
        if has_obstacles:
            clr = np.full((int((self.arm.link_mm > 0).sum()), kept_f.size), -1.0)
            clr[:, kept_f] = link_clearance_mm(self.q, self.obstacles, self.arm).T
            clr_min = clr.min(0)
            bounds = sweep_bound_mm(offsets * steps, self.arm)  # per offset and link
        sure_u, sure_v, test_u, test_v = [], [], [], []
        for k, d in enumerate(offsets):
            shift = int(d[0] * n * n + d[1] * n + d[2])  # > 0: offsets are lexicographically positive
            a, b = slice(0, kept_f.size - shift), slice(shift, None)
            ok = inside[int(d[1]), int(d[2])][a] & kept_f[b]
            ok &= (gx[a] - gx[b]) ** 2 + (gy[a] - gy[b]) ** 2 < p.alpha_mm ** 2
            ok &= (cell[a] == cell[b]) | (types[a] == types[b])
            if has_obstacles:  # the sweep bound depends on the offset only: certify whole slices
                sure = ok & (clr_min[a] + clr_min[b] > bounds[k].max())
                rest = np.flatnonzero(ok & ~sure)  # per link, on the few left
                ra, rb = rest, rest + shift
                per_link = np.all(clr[:, ra] + clr[:, rb] > bounds[k][:, None], axis=0)
                sure[rest[per_link]] = True
                test = rest[~per_link]
                test_u.append(ids_f[test]), test_v.append(ids_f[test + shift])
                ok = sure
            sure_u.append(ids_f[a][ok]), sure_v.append(ids_f[b][ok])
        u, v = np.concatenate(sure_u), np.concatenate(sure_v)
        if has_obstacles:
            tu, tv = np.concatenate(test_u), np.concatenate(test_v)
            c = clr[:, kept_f].T
            free = motion_free(self.q[tu], self.q[tv], self.obstacles, self.arm, c[tu], c[tv])
            u, v = np.concatenate([u, tu[free]]), np.concatenate([v, tv[free]])
        return u, v

    @property
    def vertices(self) -> int:
        return len(self.q)

    def _tree(self, goal: int) -> np.ndarray:
        tree = self._trees.get(goal)
        if tree is None:
            _, tree = breadth_first_order(self.csr, goal, directed=True, return_predecessors=True)
            self._trees[goal] = tree
        return tree

    def snap(self, start_xy, goal_xy):
        """Nearest vertices to start and goal. A redundant arm reaches almost every spot with
        several configurations, which may lie in different components: when the two nearest
        vertices are not connected, prefer the pair, each within snap_tol_mm of its nearest,
        that is connected (least summed distance). Returns (s, g, connected)."""
        x, y = self._x, self._y
        ds = np.sqrt((x - start_xy[0]) ** 2 + (y - start_xy[1]) ** 2)
        dg = np.sqrt((x - goal_xy[0]) ** 2 + (y - goal_xy[1]) ** 2)
        s, g = int(ds.argmin()), int(dg.argmin())
        if self.component[s] == self.component[g]:
            return s, g, True
        tol = self.params.cell_mm if self.params.snap_tol_mm is None else self.params.snap_tol_mm
        cs = np.flatnonzero(ds <= ds[s] + tol)
        cg = np.flatnonzero(dg <= dg[g] + tol)
        same = self.component[cs][:, None] == self.component[cg][None, :]
        if not same.any():
            return s, g, False
        total = np.where(same, ds[cs][:, None] + dg[cg][None, :], np.inf)
        i, j = np.unravel_index(total.argmin(), total.shape)
        return int(cs[i]), int(cg[j]), True

    def query(self, start_xy, goal_xy) -> dict:
        """BFS path (vertex ids, start first) between the vertices nearest start and goal."""
        t0 = time.perf_counter()
        start_xy, goal_xy = np.asarray(start_xy, float), np.asarray(goal_xy, float)
        if self.vertices == 0:
            raise InputError("the graph is empty: every configuration collides with an obstacle")
        s, g, connected = self.snap(start_xy, goal_xy)
        path = []
        if connected:
            tree = self._tree(g)
            v = s
            path.append(v)
            while v != g:
                v = int(tree[v])
                path.append(v)
        return {"start": s, "goal": g, "reachable": connected, "path": path,
                "query_s": time.perf_counter() - t0}


def inside_obstacle(xy, obstacles) -> bool:
    sq = as_squares(obstacles)
    return bool(np.any((np.abs(xy[0] - sq[:, 0]) <= sq[:, 2] / 2) & (np.abs(xy[1] - sq[:, 1]) <= sq[:, 2] / 2)))
