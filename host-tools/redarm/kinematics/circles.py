"""Circle-circle intersections, vectorised: the closed-form boundaries of the feasible psi sets."""
import numpy as np

# Circles this close to tangent (relative to their size) count as tangent: a target on the
# reach boundary has exactly one feasible psi, and rounding must not lose it.
TANGENT_TOL = 1e-11


def intersect(c1, r1, c2, r2):
    """Intersections of circle(c1, r1) and circle(c2, r2): points (..., 2, 2), ok (..., 2).

    Centres (..., 2), radii (...) broadcast. Concentric circles give none; tangent circles
    (within TANGENT_TOL) give their touching point twice.
    """
    c1 = np.asarray(c1, dtype=float)
    c2 = np.asarray(c2, dtype=float)
    r1 = np.asarray(r1, dtype=float)
    r2 = np.asarray(r2, dtype=float)
    d_vec = c2 - c1
    d = np.hypot(d_vec[..., 0], d_vec[..., 1])
    scale = np.maximum(1.0, r1 + r2)
    tol = TANGENT_TOL * scale
    ok = (d > tol) & (d <= r1 + r2 + tol) & (d >= np.abs(r1 - r2) - tol)
    safe_d = np.where(d > tol, d, 1.0)
    a = (d * d + r1 * r1 - r2 * r2) / (2.0 * safe_d)  # distance from c1 to the chord
    h = np.sqrt(np.clip(r1 * r1 - a * a, 0.0, None))
    ux = d_vec[..., 0] / safe_d
    uy = d_vec[..., 1] / safe_d
    mx = c1[..., 0] + a * ux
    my = c1[..., 1] + a * uy
    p_plus = np.stack([mx - h * uy, my + h * ux], axis=-1)
    p_minus = np.stack([mx + h * uy, my - h * ux], axis=-1)
    pts = np.stack([p_plus, p_minus], axis=-2)
    return pts, np.stack([ok, ok], axis=-1)


def psi_of_wrist(target, w_pts, w_ok):
    """Link-3 orientation psi for link-2 ends w_pts (..., n, 2) about target (..., 2); NaN when not ok."""
    dx = target[..., None, 0] - w_pts[..., 0]
    dy = target[..., None, 1] - w_pts[..., 1]
    return np.where(w_ok, np.arctan2(dy, dx), np.nan)
