"""Camera-to-table calibration of the thesis (ch. 4): four known positions, a perspective
transform to a 500 x 800 top view, and eq. 4.4-4.5 from top-view pixels to workspace mm.

The four world points P0..P3 go, in order, to the top-view corners (0, 0), (W-1, 0),
(W-1, H-1), (0, H-1). Eq. 4.4-4.5 (x = (500 - u)/500 * 0.5 m, y = (400 - v)/400 * 0.4 m) is,
for the thesis's points, world = P0 + (u/W)(P1 - P0) + (v/H)(P3 - P0); other rectangles of
world points use the same form. Note the thesis's own slight inconsistency, kept on purpose:
the corners sit at W-1 and H-1 but the equations divide by W and H, so the far corners map
1 mm short of the calibration points (0.2 % of the span).
"""
import json
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np

from ..errors import InputError

TOP_W, TOP_H = 500, 800
THESIS_WORLD_MM = ((500.0, 400.0), (0.0, 400.0), (0.0, -400.0), (500.0, -400.0))
THESIS_IMAGE_PX = ((580.0, 219.0), (521.0, 51.0), (180.0, 45.0), (126.0, 208.0))


def _four_points(pts, what):
    try:
        a = np.asarray(pts, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{what}: expected four [x, y] pairs of numbers") from None
    if a.shape != (4, 2) or not np.all(np.isfinite(a)):
        raise InputError(f"{what}: expected four [x, y] pairs of finite numbers, got shape {a.shape}")
    return a


def _check_quad(a, what, min_side):
    """Four points forming a convex quadrilateral, no three (nearly) collinear."""
    for i in range(4):
        for j in range(i + 1, 4):
            if np.hypot(*(a[i] - a[j])) < min_side:
                raise InputError(f"{what}: points {i + 1} and {j + 1} coincide (degenerate calibration)")
    cross = []
    for i in range(4):
        (px, py), (qx, qy), (rx, ry) = a[i], a[(i + 1) % 4], a[(i + 2) % 4]
        cross.append(float((qx - px) * (ry - qy) - (qy - py) * (rx - qx)))
    span = max(np.ptp(a[:, 0]), np.ptp(a[:, 1]))
    if min(abs(c) for c in cross) < 0.01 * span * span:
        raise InputError(f"{what}: three of the four points are collinear (degenerate calibration)")
    if not (all(c > 0 for c in cross) or all(c < 0 for c in cross)):
        raise InputError(f"{what}: the four points do not form a convex quadrilateral in order "
                         "(each point must be given in the order of the world points)")


@dataclass
class Calibration:
    image_points: np.ndarray  # (4, 2) px, in the order of world_points_mm
    world_points_mm: np.ndarray  # (4, 2) mm
    top_size: tuple = (TOP_W, TOP_H)
    source: str = "given"
    H: np.ndarray = field(init=False, repr=False)  # image px -> top-view px

    def __post_init__(self):
        self.image_points = _four_points(self.image_points, "image_points")
        self.world_points_mm = _four_points(self.world_points_mm, "world_points_mm")
        _check_quad(self.image_points, "image_points", 2.0)
        _check_quad(self.world_points_mm, "world_points_mm", 10.0)
        w = self.world_points_mm
        if np.hypot(*(w[0] + w[2] - w[1] - w[3])) > 0.01 * np.hypot(*(w[2] - w[0])):
            raise InputError("world_points_mm must be the corners of a rectangle (in order), as in the thesis")
        W, Hh = self.top_size
        dst = np.float32([(0, 0), (W - 1, 0), (W - 1, Hh - 1), (0, Hh - 1)])
        self.H = cv2.getPerspectiveTransform(self.image_points.astype(np.float32), dst)
        if not np.all(np.isfinite(self.H)) or abs(np.linalg.det(self.H)) < 1e-12:
            raise InputError("the calibration's perspective transform is singular (degenerate points)")
        self.H_inv = np.linalg.inv(self.H)
        self._ex = (w[1] - w[0]) / W  # mm per top-view px along u
        self._ey = (w[3] - w[0]) / Hh  # ... along v

    # -- mappings ------------------------------------------------------------------------------
    def image_to_top(self, pts_px) -> np.ndarray:
        p = np.asarray(pts_px, dtype=np.float64).reshape(-1, 1, 2)
        return cv2.perspectiveTransform(p, self.H).reshape(-1, 2)

    def top_to_world(self, uv) -> np.ndarray:
        """Eq. 4.4-4.5 (general form for any rectangle of world points), mm."""
        uv = np.asarray(uv, dtype=np.float64).reshape(-1, 2)
        return self.world_points_mm[0] + uv[:, :1] * self._ex + uv[:, 1:] * self._ey

    def world_to_top(self, xy_mm) -> np.ndarray:
        xy = np.asarray(xy_mm, dtype=np.float64).reshape(-1, 2) - self.world_points_mm[0]
        m = np.stack([self._ex, self._ey], axis=1)
        return np.linalg.solve(m, xy.T).T

    def image_to_world(self, pts_px) -> np.ndarray:
        return self.top_to_world(self.image_to_top(pts_px))

    def world_to_image(self, xy_mm) -> np.ndarray:
        p = self.world_to_top(xy_mm).reshape(-1, 1, 2)
        return cv2.perspectiveTransform(p, self.H_inv).reshape(-1, 2)

    def warp_top(self, frame):
        """The thesis's corrected view: the calibration quadrilateral as a 500 x 800 image."""
        return cv2.warpPerspective(frame, self.H, tuple(self.top_size))

    # -- files ---------------------------------------------------------------------------------
    def to_dict(self) -> dict:
        return {"image_points": self.image_points.tolist(), "world_points_mm": self.world_points_mm.tolist(),
                "top_view_px": list(self.top_size), "source": self.source,
                "homography_image_to_top": self.H.tolist()}

    def save(self, path) -> None:
        try:
            Path(path).write_text(json.dumps(self.to_dict(), indent=2) + "\n")
        except OSError as exc:
            raise InputError(f"cannot write the calibration {path}: {exc.strerror}") from None


def thesis_calibration() -> Calibration:
    return Calibration(np.array(THESIS_IMAGE_PX), np.array(THESIS_WORLD_MM), source="thesis")


def load_calibration(spec) -> Calibration:
    """`thesis` or the path of a JSON file with image_points and world_points_mm."""
    if spec is None:
        raise InputError("a calibration is needed: --calib FILE (from `redarm vision calibrate`) or --calib thesis")
    if str(spec) == "thesis":
        return thesis_calibration()
    path = Path(spec)
    try:
        text = path.read_text()
    except OSError as exc:
        raise InputError(f"cannot read the calibration {path}: {exc.strerror}") from None
    if not text.strip():
        raise InputError(f"the calibration {path} is empty")
    try:
        doc = json.loads(text)
    except ValueError as exc:
        raise InputError(f"the calibration {path} is not JSON: {exc}") from None
    if not isinstance(doc, dict) or "image_points" not in doc or "world_points_mm" not in doc:
        raise InputError(f"the calibration {path} needs image_points and world_points_mm (four pairs each)")
    size = doc.get("top_view_px", [TOP_W, TOP_H])
    try:
        size = (int(size[0]), int(size[1]))
    except (TypeError, ValueError, IndexError):
        raise InputError(f"the calibration {path}: top_view_px must be [width, height]") from None
    if min(size) < 2:
        raise InputError(f"the calibration {path}: top_view_px must be at least 2 x 2")
    try:
        return Calibration(doc["image_points"], doc["world_points_mm"], size, source=str(path))
    except InputError as exc:
        raise InputError(f"the calibration {path}: {exc}") from None
