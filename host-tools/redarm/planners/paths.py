"""Desired tool paths (line, arc, point list) divided into N points, and argument parsing."""
import json
import math
from pathlib import Path

import numpy as np

from ..errors import InputError


def parse_floats(text: str, count: int, what: str) -> list:
    """'a,b,c' -> [a, b, c] with exactly `count` finite numbers, or a one-line InputError."""
    parts = [p.strip() for p in str(text).split(",")]
    try:
        values = [float(p) for p in parts]
    except ValueError:
        raise InputError(f"{what}: expected {count} comma-separated numbers, got {text!r}") from None
    if len(values) != count:
        raise InputError(f"{what}: expected {count} comma-separated numbers, got {len(values)}")
    if not all(math.isfinite(v) for v in values):
        raise InputError(f"{what}: numbers must be finite, got {text!r}")
    return values


def _count(n_points: int) -> int:
    if int(n_points) != n_points or n_points < 2:
        raise InputError("a path needs at least 2 points (--points)")
    return int(n_points)


def line_points(x0, y0, x1, y1, n_points: int) -> np.ndarray:
    """N points equally spaced on the segment, both ends included."""
    n = _count(n_points)
    if x0 == x1 and y0 == y1:
        raise InputError("the line is empty: its two ends are the same point")
    t = np.linspace(0.0, 1.0, n)[:, None]
    return (1 - t) * np.array([x0, y0]) + t * np.array([x1, y1])


def arc_points(cx, cy, r_mm, from_deg, to_deg, n_points: int) -> np.ndarray:
    """N points equally spaced along the arc of centre (cx, cy), from_deg -> to_deg (CCW if to > from)."""
    n = _count(n_points)
    if not r_mm > 0:
        raise InputError("the arc's radius must be > 0 mm")
    if from_deg == to_deg:
        raise InputError("the arc is empty: FROM_DEG equals TO_DEG")
    a = np.radians(np.linspace(from_deg, to_deg, n))
    return np.stack([cx + r_mm * np.cos(a), cy + r_mm * np.sin(a)], axis=-1)


def load_points(path) -> np.ndarray:
    """Points from a file: JSON [[x, y], ...] or text with one 'x,y' (or 'x y') per line; '#' comments."""
    try:
        text = Path(path).read_text()
    except OSError as exc:
        raise InputError(f"cannot read points file {path}: {exc.strerror}") from None
    try:
        if text.lstrip().startswith("["):
            pts = np.asarray(json.loads(text), dtype=float)
        else:
            rows = [ln.split("#")[0].replace(",", " ").split() for ln in text.splitlines()]
            pts = np.asarray([[float(v) for v in r] for r in rows if r], dtype=float)
    except (ValueError, TypeError):
        raise InputError(f"points file {path}: every point must be two numbers x, y") from None
    return check_points(pts, f"points file {path}")


def check_points(pts, what="path") -> np.ndarray:
    pts = np.asarray(pts, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise InputError(f"{what}: every point must be two numbers x, y")
    if len(pts) < 2:
        raise InputError(f"{what}: a path needs at least 2 points, got {len(pts)}")
    if not np.all(np.isfinite(pts)):
        raise InputError(f"{what}: coordinates must be finite numbers")
    return pts


def resample(pts, n_points: int) -> np.ndarray:
    """N points equally spaced by arc length along a polyline (the ends kept)."""
    n = _count(n_points)
    pts = check_points(pts)
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    if s[-1] == 0:
        raise InputError("the path is empty: all its points coincide")
    t = np.linspace(0.0, s[-1], n)
    return np.stack([np.interp(t, s, pts[:, 0]), np.interp(t, s, pts[:, 1])], axis=-1)
