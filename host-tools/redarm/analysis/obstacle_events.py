"""Where along psi a link starts or stops touching a square: the boundaries of collision, vectorised.

A link's contact with a square can only begin or end when a joint crosses an edge of the
square or a corner crosses a link. For a wrist target P and link-3 orientation psi:
  - link 1 (O-E): a corner on it, or E on an edge: theta1 values independent of P, turned into
    psi like the theta1 limits (E fixed, W on circle(E, l2) and circle(P, l3));
  - link 3 (W-P): a corner on it (psi along P - c), or W on an edge (circle(P, l3) cut by it);
  - link 2 (E-W): a corner c on it. Then W = E + l2 (c - E)/|c - E| is a curve in theta1 alone,
    the same for every target; the events are where circle(P, l3) crosses that curve, found
    by sign changes of |W - P|^2 - l3^2 over a fine theta1 grid and bisection.
With these and the limit boundaries, a midpoint test per arc decides collision exactly, up to
a link-2 tangency narrower than the theta1 grid.
"""
import numpy as np

from ..arm import ArmModel
from ..kinematics.circles import intersect, psi_of_wrist

CURVE_SAMPLES = 721
BISECT_STEPS = 40


def _corners(squares) -> np.ndarray:
    """(M, 4, 2) corners, counter-clockwise."""
    h = squares[:, 2:3] / 2
    cx, cy = squares[:, 0:1], squares[:, 1:2]
    return np.stack([np.concatenate(p, 1) for p in ((cx - h, cy - h), (cx + h, cy - h),
                                                   (cx + h, cy + h), (cx - h, cy + h))], axis=1)


def _segment_circle(a, b, centre, r):
    """Points where segment a-b (E, 2) meets circle(centre (..., 2), r): (..., E, 2, 2), ok (..., E, 2)."""
    d = b - a
    f = a - centre[..., None, :]
    qa = np.sum(d * d, axis=-1)
    qb = 2 * np.sum(f * d, axis=-1)
    qc = np.sum(f * f, axis=-1) - r * r
    disc = qb * qb - 4 * qa * qc
    root = np.sqrt(np.clip(disc, 0.0, None))
    ts = np.stack([(-qb - root) / (2 * qa), (-qb + root) / (2 * qa)], axis=-1)
    ok = (disc >= 0)[..., None] & (ts >= 0) & (ts <= 1)
    pts = a[..., None, :] + ts[..., None] * d[..., None, :]
    return pts, ok


def theta1_events(squares, arm: ArmModel) -> np.ndarray:
    """theta1 values where link 1 starts or stops touching a square (target independent)."""
    l1 = float(arm.link_mm[0])
    corners = _corners(squares).reshape(-1, 2)
    near = np.hypot(corners[:, 0], corners[:, 1]) <= l1
    out = list(np.arctan2(corners[near, 1], corners[near, 0]))
    a = corners.reshape(-1, 4, 2)
    b = np.roll(a, -1, axis=1)
    pts, ok = _segment_circle(a.reshape(-1, 2), b.reshape(-1, 2), np.zeros(2), l1)
    out += list(np.arctan2(pts[ok][:, 1], pts[ok][:, 0]))
    return np.array(out)


def _psi_from_theta1(wrist, theta1, arm):
    l1, l2, l3 = (float(v) for v in arm.link_mm[:3])
    cands = []
    for b in theta1:
        elbow = l1 * np.array([np.cos(b), np.sin(b)])
        pts, ok = intersect(elbow, l2, wrist, l3)
        cands.append(psi_of_wrist(wrist, pts, ok))
    return cands


def _link3_events(wrist, squares, arm):
    l3 = float(arm.link_mm[2])
    corners = _corners(squares).reshape(-1, 2)
    rel = wrist[:, None, :] - corners[None]  # from each corner to the target
    dist = np.hypot(rel[..., 0], rel[..., 1])
    along = np.where(dist <= l3, np.arctan2(rel[..., 1], rel[..., 0]), np.nan)
    a = corners.reshape(-1, 4, 2)
    b = np.roll(a, -1, axis=1)
    pts, ok = _segment_circle(a.reshape(-1, 2), b.reshape(-1, 2), wrist, l3)  # (N, E, 2, 2)
    n = wrist.shape[0]
    crossing = psi_of_wrist(wrist, pts.reshape(n, -1, 2), ok.reshape(n, -1))
    return [along, crossing]


def _link2_events(wrist, squares, arm):
    """Corner on link 2: circle(P, l3) against the curve W(theta1) of each corner."""
    l1, l2, l3 = (float(v) for v in arm.link_mm[:3])
    b = np.linspace(arm.min_rad[0], arm.max_rad[0], CURVE_SAMPLES)
    corners = _corners(squares).reshape(-1, 2)
    out = []
    for c in corners:
        def curve(theta1):
            e = l1 * np.stack([np.cos(theta1), np.sin(theta1)], axis=-1)
            to_c = c - e
            dist = np.hypot(to_c[..., 0], to_c[..., 1])
            w = e + l2 * to_c / np.maximum(dist, 1e-12)[..., None]
            # beyond dist = l2 the corner is past W: such roots are spare candidates, and
            # keeping them is what catches the contact that begins at W itself
            return w, dist > 0

        w, on = curve(b)  # (S, 2): the same for every target
        h = np.sum((w[None] - wrist[:, None, :]) ** 2, axis=-1) - l3 * l3  # (N, S)
        change = (np.sign(h[:, :-1]) != np.sign(h[:, 1:])) & on[None, :-1] & on[None, 1:]
        rows, cols = np.nonzero(change)
        if rows.size == 0:
            continue
        lo, hi = b[cols], b[cols + 1]
        h_lo = h[rows, cols]
        p = wrist[rows]
        for _ in range(BISECT_STEPS):
            mid = 0.5 * (lo + hi)
            wm, _ = curve(mid)
            hm = np.sum((wm - p) ** 2, axis=-1) - l3 * l3
            left = np.sign(hm) == np.sign(h_lo)
            lo = np.where(left, mid, lo)
            h_lo = np.where(left, hm, h_lo)
            hi = np.where(left, hi, mid)
        wr, _ = curve(0.5 * (lo + hi))
        psi = np.arctan2(p[:, 1] - wr[:, 1], p[:, 0] - wr[:, 0])
        counts = np.bincount(rows, minlength=wrist.shape[0])
        col = np.arange(rows.size) - (np.cumsum(counts) - counts)[rows]  # rows come sorted
        block = np.full((wrist.shape[0], int(counts.max())), np.nan)
        block[rows, col] = psi
        out.append(block)
    return out


def collision_psi_events(wrist, squares, arm: ArmModel) -> np.ndarray:
    """(N, M) psi values where some link starts or stops touching a square, NaN-padded."""
    wrist = np.asarray(wrist, dtype=float).reshape(-1, 2)
    if squares.shape[0] == 0:
        return np.zeros((wrist.shape[0], 0))
    parts = _psi_from_theta1(wrist, theta1_events(squares, arm), arm)
    parts += _link3_events(wrist, squares, arm)
    parts += _link2_events(wrist, squares, arm)
    parts = [p.reshape(wrist.shape[0], -1) for p in parts if p.size]
    return np.concatenate(parts, axis=1) if parts else np.zeros((wrist.shape[0], 0))
