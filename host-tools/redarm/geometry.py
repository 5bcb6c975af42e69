"""Collision of the arm's links (segments) with axis-aligned square obstacles, vectorised.

An obstacle is (cx_mm, cy_mm, side_mm), the square's centre and side (thesis ch. 2 and 4: centre
(195, 90), side 31 + 49 = 80 mm). A link touches a square when the closed segment and the
closed square share a point. The planners reuse these functions.
"""
import math

import numpy as np

from .errors import InputError
from .kinematics import joint_points

THESIS_OBSTACLE = (195.0, 90.0, 80.0)


def parse_obstacle(text: str) -> tuple:
    """'CX,CY,SIDE' (mm) -> (cx, cy, side), or an InputError that says what is wrong."""
    parts = str(text).replace(" ", "").split(",")
    if len(parts) != 3:
        raise InputError(f"obstacle {text!r}: expected CX,CY,SIDE in mm, e.g. 195,90,80")
    try:
        cx, cy, side = (float(p) for p in parts)
    except ValueError:
        raise InputError(f"obstacle {text!r}: CX, CY and SIDE must be numbers") from None
    if not all(math.isfinite(v) for v in (cx, cy, side)):
        raise InputError(f"obstacle {text!r}: values must be finite")
    if side <= 0:
        raise InputError(f"obstacle {text!r}: SIDE must be positive")
    return (cx, cy, side)


def as_squares(obstacles) -> np.ndarray:
    """(M, 3) array of (cx, cy, side) from tuples or 'CX,CY,SIDE' strings; (0, 3) for none."""
    if obstacles is None:
        obstacles = ()
    if isinstance(obstacles, np.ndarray):
        sq = obstacles.astype(float).reshape(-1, 3)
    else:
        rows = [parse_obstacle(o) if isinstance(o, str) else tuple(float(v) for v in o) for o in obstacles]
        sq = np.asarray(rows, dtype=float).reshape(-1, 3)
    if not np.all(np.isfinite(sq)) or np.any(sq[:, 2] <= 0):
        raise InputError("obstacles need finite centres and positive sides")
    return sq


def segments_hit_squares(p0, p1, squares, margin_mm: float = 0.0) -> np.ndarray:
    """(..., M) True where segment p0-p1 (..., 2) touches square m (M, 3), each square grown
    by margin_mm on every side (a clearance for the links' width).

    Separating axes of a segment and a box: x, y, and the segment's normal. The segment meets
    the closed box exactly when no axis separates them; a zero-length segment is a point.
    """
    p0 = np.asarray(p0, dtype=float)[..., None, :]
    p1 = np.asarray(p1, dtype=float)[..., None, :]
    sq = as_squares(squares) if not isinstance(squares, np.ndarray) else squares
    centre = sq[:, :2]
    half = 0.5 * sq[:, 2] + float(margin_mm)
    lo = np.minimum(p0, p1)
    hi = np.maximum(p0, p1)
    overlap = np.all((hi >= centre - half[:, None]) & (lo <= centre + half[:, None]), axis=-1)
    d = p1 - p0
    rel = centre - p0
    across = np.abs(d[..., 0] * rel[..., 1] - d[..., 1] * rel[..., 0])  # |n . (centre - p0)|
    extent = half * (np.abs(d[..., 0]) + np.abs(d[..., 1]))
    return overlap & (across <= extent)


def points_collide(points, squares, margin_mm: float = 0.0) -> np.ndarray:
    """(...) True where any link of the chain points (..., P, 2) touches any square."""
    sq = as_squares(squares) if not isinstance(squares, np.ndarray) else squares
    if sq.shape[0] == 0:
        return np.zeros(np.shape(points)[:-2], dtype=bool)
    pts = np.asarray(points, dtype=float)
    hits = segments_hit_squares(pts[..., :-1, :], pts[..., 1:, :], sq, margin_mm)  # (..., P-1, M)
    return np.any(hits, axis=(-1, -2))


def config_collides(q, squares, arm=None, margin_mm: float = 0.0) -> np.ndarray:
    """(...) True where configuration q (..., 3|4) has a link touching a square."""
    return points_collide(joint_points(q, arm), squares, margin_mm)
