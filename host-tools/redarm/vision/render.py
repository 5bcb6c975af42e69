"""Synthetic camera frames for tests and benchmarks: coloured squares on a table seen through a
known perspective, so the true position of every object is known exactly.

A camera is a homography from table mm to image px. `thesis_camera()` is the one the thesis's
calibration implies (its four table points land on its four published image points); a
`close_camera()` looks more steeply and fills the frame. Frames can carry sensor noise, blur,
a lighting gain and gradient, and distractor objects of other colours.
"""
import functools
from dataclasses import dataclass

import cv2
import numpy as np

from .calibration import THESIS_IMAGE_PX, THESIS_WORLD_MM

RED_BGR = (30, 25, 200)
BLUE_BGR = (190, 90, 20)
GREEN_BGR = (60, 170, 40)


@dataclass
class Camera:
    world_to_image: np.ndarray  # 3x3, table mm -> image px
    size: tuple = (640, 480)  # width, height

    def project(self, xy_mm) -> np.ndarray:
        p = np.asarray(xy_mm, dtype=np.float64).reshape(-1, 1, 2)
        return cv2.perspectiveTransform(p, self.world_to_image).reshape(-1, 2)

    def image_points(self, world_mm=THESIS_WORLD_MM) -> np.ndarray:
        return self.project(world_mm)


def _camera(image_px, size=(640, 480)) -> Camera:
    H = cv2.getPerspectiveTransform(np.float32(THESIS_WORLD_MM), np.float32(image_px))
    return Camera(H, size)


def thesis_camera() -> Camera:
    return _camera(THESIS_IMAGE_PX)


def close_camera() -> Camera:
    return _camera(((610, 455), (545, 30), (95, 30), (30, 455)))


@dataclass
class Square:
    x_mm: float
    y_mm: float
    side_mm: float = 31.0
    bgr: tuple = RED_BGR
    angle_deg: float = 0.0  # about its centre; 0 keeps it axis-aligned like the planners' squares

    def corners_mm(self) -> np.ndarray:
        h = self.side_mm / 2
        a = np.radians(self.angle_deg)
        r = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
        return np.array([[-h, -h], [h, -h], [h, h], [-h, h]]) @ r.T + (self.x_mm, self.y_mm)


@dataclass
class Look:
    noise_sigma: float = 0.0  # grey levels
    blur_px: float = 0.0  # Gaussian sigma
    gain: float = 1.0  # overall lighting
    gradient: float = 0.0  # extra gain from left to right (-1..1)
    seed: int = 0


def table_image(size=(640, 480), seed=0) -> np.ndarray:
    """A light wooden-grey table with faint grain, the same for a given seed (a copy)."""
    return _table(tuple(size), int(seed)).copy()


@functools.lru_cache(maxsize=4)
def _table(size, seed):
    w, h = size
    rng = np.random.default_rng(seed)
    base = np.empty((h, w, 3), np.float32)
    base[:] = (150, 165, 175)
    grain = cv2.GaussianBlur(rng.normal(0, 1, (h, w)).astype(np.float32), (0, 0), 3, sigmaY=0.8) * 18
    return base + grain[..., None]


def render(camera: Camera, squares, look: Look = None, background=None) -> np.ndarray:
    """A BGR uint8 frame of the squares (drawn in order, the last on top)."""
    look = look or Look()
    img = table_image(camera.size) if background is None else background.astype(np.float32)
    for sq in squares:
        pts = np.round(camera.project(sq.corners_mm()) * 16).astype(np.int32)  # 4 bits of subpixel
        x0, y0 = np.maximum(pts.min(0) // 16 - 2, 0)
        x1, y1 = np.minimum(pts.max(0) // 16 + 3, (img.shape[1], img.shape[0]))
        if x1 <= x0 or y1 <= y0:
            continue  # outside the frame
        layer = np.zeros((y1 - y0, x1 - x0), np.uint8)
        cv2.fillConvexPoly(layer, pts - np.int32([x0 * 16, y0 * 16]), 255, lineType=cv2.LINE_AA, shift=4)
        a = layer.astype(np.float32)[..., None] / 255.0
        img[y0:y1, x0:x1] = img[y0:y1, x0:x1] * (1 - a) + np.float32(sq.bgr) * a
    w = camera.size[0]
    gain = look.gain * (1 + look.gradient * (np.arange(w, dtype=np.float32) / max(1, w - 1) - 0.5))
    img = img * gain[None, :, None]
    if look.blur_px > 0:
        img = cv2.GaussianBlur(img, (0, 0), look.blur_px)
    if look.noise_sigma > 0:
        noise = np.empty((img.shape[0], img.shape[1] * 3), np.float32)  # one channel: every colour gets noise
        cv2.setRNGSeed(int(look.seed))
        cv2.randn(noise, 0.0, float(look.noise_sigma))
        img += noise.reshape(img.shape)
    return np.clip(img, 0, 255).astype(np.uint8)


def write_video(path, frames, fps=10.0) -> None:
    """Frames to a video file (MJPG in .avi: written and read by every OpenCV build)."""
    frames = list(frames)
    h, w = frames[0].shape[:2]
    out = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), float(fps), (w, h))
    if not out.isOpened():
        raise OSError(f"cannot write a video to {path}")
    for f in frames:
        out.write(f)
    out.release()
