"""Clearances of the arm's links from square obstacles, and certified collision-free motions.

The hit test itself is the shared one, redarm.geometry (kin-py's): `arm_hits` here is a
thin call to it. What the planners add is a distance (how far each link is from the nearest
square) and, from it, a certificate that a whole joint-space motion is free.

Squares are arrays (M, 3) of (cx_mm, cy_mm, side_mm). Configurations are (..., 3|4) radians.
"""
import numpy as np

from .. import geometry
from ..arm import default_arm


def as_squares(squares) -> np.ndarray:
    """(M, 3) float array of (cx, cy, side); rejects NaN and non-positive sides."""
    rows = np.asarray(squares if squares is not None else [], dtype=float).reshape(-1, 3)
    return geometry.as_squares(rows.tolist())


def _boxes(sq, margin_mm=0.0):
    half = sq[:, 2] / 2 + margin_mm
    return sq[:, 0] - half, sq[:, 0] + half, sq[:, 1] - half, sq[:, 1] + half


def arm_hits(q, squares, arm=None, margin_mm=0.0) -> np.ndarray:
    """(...,) True where any link of configuration q touches any square (grown by margin)."""
    return geometry.config_collides(q, as_squares(squares), arm, margin_mm)


def _link_ends(q, arm):
    """[(x0, y0, x1, y1)] per link of non-zero length, each (...,): flat arrays are what
    keep the per-configuration cost of a clearance to a few dozen float operations."""
    arm = arm if arm is not None else default_arm()
    q = np.asarray(q, dtype=float)
    ang = np.cumsum(q, axis=-1)
    x, y = np.zeros(q.shape[:-1]), np.zeros(q.shape[:-1])
    ends = []
    for k, length in enumerate(arm.link_mm):
        a = ang[..., min(k, q.shape[-1] - 1)]  # theta4 = 0 when only three angles are given
        nx, ny = (x + length * np.cos(a), y + length * np.sin(a)) if length > 0 else (x, y)
        if length > 0:
            ends.append((x, y, nx, ny))
        x, y = nx, ny
    return ends


def _seg_box_dist(x0, y0, x1, y1, lo_x, hi_x, lo_y, hi_y):
    """Euclidean distance from segments to one box, 0 where they touch it."""
    dx, dy = x1 - x0, y1 - y0
    # touching: Liang-Barsky on both slabs (a zero direction keeps the whole [0, 1] if inside)
    with np.errstate(divide="ignore", invalid="ignore"):
        ax, bx = (lo_x - x0) / dx, (hi_x - x0) / dx
        ay, by = (lo_y - y0) / dy, (hi_y - y0) / dy
    in_x, in_y = (x0 >= lo_x) & (x0 <= hi_x), (y0 >= lo_y) & (y0 <= hi_y)
    fx, fy = dx == 0, dy == 0
    t_lo = np.maximum(np.maximum(np.where(fx, 0.0, np.minimum(ax, bx)), np.where(fy, 0.0, np.minimum(ay, by))), 0.0)
    t_hi = np.minimum(np.minimum(np.where(fx, 1.0, np.maximum(ax, bx)), np.where(fy, 1.0, np.maximum(ay, by))), 1.0)
    touch = (t_lo <= t_hi) & (~fx | in_x) & (~fy | in_y)
    # apart: the minimum is at a segment end or at a box corner
    def box_d2(x, y):
        ex = np.maximum(np.maximum(lo_x - x, x - hi_x), 0.0)
        ey = np.maximum(np.maximum(lo_y - y, y - hi_y), 0.0)
        return ex * ex + ey * ey
    d2 = np.minimum(box_d2(x0, y0), box_d2(x1, y1))
    inv = 1.0 / np.maximum(dx * dx + dy * dy, 1e-300)
    for cx, cy in ((lo_x, lo_y), (hi_x, hi_y), (lo_x, hi_y), (hi_x, lo_y)):
        t = np.clip(((cx - x0) * dx + (cy - y0) * dy) * inv, 0.0, 1.0)
        ex, ey = x0 + t * dx - cx, y0 + t * dy - cy
        d2 = np.minimum(d2, ex * ex + ey * ey)
    return np.where(touch, 0.0, np.sqrt(d2))


def clearance_mm(q, squares, arm=None) -> np.ndarray:
    """(...,) smallest distance from the links of q to any square (0 when touching; inf if none)."""
    return link_clearance_mm(q, squares, arm).min(axis=-1)


def link_clearance_mm(q, squares, arm=None, need=None) -> np.ndarray:
    """(..., L) per link of non-zero length: its distance to the nearest square. With `need`
    ((N, L) bool, q flat (N, 3)), only those entries are computed; the others are inf."""
    sq = as_squares(squares)
    cols = []
    for k, (x0, y0, x1, y1) in enumerate(_link_ends(q, arm)):
        best = np.full(x0.shape, np.inf)
        if need is not None:
            idx = np.flatnonzero(need[:, k])
            x0, y0, x1, y1 = x0[idx], y0[idx], x1[idx], y1[idx]
        part = np.full(x0.shape, np.inf)
        for box in zip(*_boxes(sq)):
            part = np.minimum(part, _seg_box_dist(x0, y0, x1, y1, *box))
        if need is not None:
            best[idx] = part
        else:
            best = part
        cols.append(best)
    return np.stack(cols, axis=-1)


_REACH = {}


def _reach(link_mm, n_joints):
    """(n_joints, L) chain length from joint i to the far end of each non-zero link k (0 if k < i)."""
    key = (tuple(link_mm), n_joints)
    if key not in _REACH:
        keep = np.flatnonzero(link_mm > 0)
        reach = np.zeros((n_joints, len(keep)))
        for col, k in enumerate(keep):
            for i in range(min(n_joints, k + 1)):
                reach[i, col] = link_mm[i:k + 1].sum()
        _REACH[key] = reach
    return _REACH[key]


def sweep_bound_mm(dq, arm) -> np.ndarray:
    """(..., L) upper bound on how far any point of each link travels during a joint-space
    line by dq: a point's speed is sum_i |dtheta_i| * (its distance from joint i), and that
    distance is at most the chain length from joint i to the link's far end."""
    dq = np.abs(np.asarray(dq, dtype=float))
    return dq @ _reach(arm.link_mm, dq.shape[-1])


def motion_free(qa, qb, squares, arm, clr_a=None, clr_b=None, max_depth=8) -> np.ndarray:
    """(E,) True where the joint-space line qa -> qb (E, 3) is certified collision-free.

    Certificate: a link is free along a piece of the motion whose end clearances sum to more
    than the piece's sweep bound for that link. A piece that fails is bisected (one more
    interpolated configuration) down to 2^-max_depth of the motion; a motion that cannot be
    certified counts as colliding (conservative). clr_a, clr_b: per-link clearances (E, L).
    """
    qa, qb = np.atleast_2d(qa), np.atleast_2d(qb)
    sq = as_squares(squares)
    if len(sq) == 0:
        return np.ones(len(qa), dtype=bool)
    clr_a = link_clearance_mm(qa, sq, arm) if clr_a is None else clr_a
    clr_b = link_clearance_mm(qb, sq, arm) if clr_b is None else clr_b
    bound = sweep_bound_mm(qb - qa, arm)
    free = (clr_a > 0).all(-1) & (clr_b > 0).all(-1)
    edge = np.flatnonzero(free & ~(clr_a + clr_b > bound).all(-1))
    # from here on only the uncertain motions: gathered once
    qa, dq, bound = qa[edge], (qb - qa)[edge], bound[edge]
    piece = np.arange(len(edge))  # each piece's motion, as an index into the gathered arrays
    t0, t1 = np.zeros(len(edge)), np.ones(len(edge))
    c0, c1 = clr_a[edge], clr_b[edge]
    need = ~(c0 + c1 > bound)  # per piece, the links not yet certified on it
    alive = np.ones(len(edge), dtype=bool)
    for _ in range(max_depth):
        if not len(piece):
            break
        tm = (t0 + t1) / 2
        cm = link_clearance_mm(qa[piece] + tm[:, None] * dq[piece], sq, arm, need)
        hit = (cm == 0).any(-1)
        alive[piece[hit]] = False
        half = bound[piece] * ((t1 - t0) / 2)[:, None]
        ok = alive[piece]
        need_l, need_r = need & ~(c0 + cm > half), need & ~(cm + c1 > half)
        left, right = ok & need_l.any(-1), ok & need_r.any(-1)
        piece = np.concatenate([piece[left], piece[right]])
        t0, t1 = np.concatenate([t0[left], tm[right]]), np.concatenate([tm[left], t1[right]])
        c0, c1 = np.concatenate([c0[left], cm[right]]), np.concatenate([cm[left], c1[right]])
        need = np.concatenate([need_l[left], need_r[right]])
    alive[piece] = False  # still uncertain at the deepest split: counted as colliding
    free[edge[~alive]] = False
    return free
