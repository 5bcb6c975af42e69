"""Colour-blob detection (thesis ch. 4): HSV threshold, morphological clean-up, regions by area.

A range is one or more (lo, hi) HSV boxes in OpenCV's scale (H 0..179, S and V 0..255); red
wraps around hue 0/180, so the default red is two boxes. Each region keeps its outer contour
so the calibration can map the footprint itself (exact under a perspective) rather than only
the image centroid (which a perspective shifts).
"""
from dataclasses import dataclass

import cv2
import numpy as np

from ..errors import InputError

# saturated, not too dark red: both ends of the hue circle
RED = (((0, 120, 70), (10, 255, 255)), ((170, 120, 70), (179, 255, 255)))
NAMED_RANGES = {
    "red": RED,
    "green": (((40, 80, 60), (85, 255, 255)),),
    "blue": (((95, 120, 60), (130, 255, 255)),),
    "yellow": (((20, 120, 90), (35, 255, 255)),),
}


@dataclass
class Region:
    centre_px: tuple  # image centroid (x, y), px
    area_px: float
    bbox_px: tuple  # x, y, w, h
    contour: np.ndarray  # (N, 2) float32, outer boundary in image px


def parse_hsv_range(text):
    """'red' or 'H0,S0,V0,H1,S1,V1[;H0,...]' -> tuple of (lo, hi) boxes; a clear error otherwise."""
    if text is None:
        return RED
    key = str(text).strip().lower()
    if key in NAMED_RANGES:
        return NAMED_RANGES[key]
    boxes = []
    for part in key.split(";"):
        try:
            v = [int(float(s)) for s in part.split(",")]
        except ValueError:
            raise InputError(f"HSV range {part!r}: expected six numbers H0,S0,V0,H1,S1,V1 or a name "
                             f"({', '.join(NAMED_RANGES)})") from None
        if len(v) != 6:
            raise InputError(f"HSV range {part!r}: expected six numbers H0,S0,V0,H1,S1,V1")
        lo, hi = tuple(v[:3]), tuple(v[3:])
        if not (0 <= lo[0] <= hi[0] <= 179 and all(0 <= lo[i] <= hi[i] <= 255 for i in (1, 2))):
            raise InputError(f"HSV range {part!r}: need 0 <= H0 <= H1 <= 179 and 0 <= S, V <= 255, lo <= hi")
        boxes.append((lo, hi))
    return tuple(boxes)


class Detector:
    """Finds the regions of one colour range in BGR frames."""

    def __init__(self, hsv_range=RED, min_area_px=30.0, kernel_px=3, largest_only=False):
        self.boxes = tuple((tuple(int(v) for v in lo), tuple(int(v) for v in hi)) for lo, hi in hsv_range)  # scalars: fast inRange
        if not self.boxes:
            raise InputError("the HSV range is empty")
        if not (np.isfinite(min_area_px) and min_area_px >= 0):
            raise InputError("the minimum area must be a finite number >= 0")
        self.min_area_px = float(min_area_px)
        self.largest_only = bool(largest_only)
        k = max(1, int(kernel_px))
        self.kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (k, k))

    def mask(self, frame_bgr) -> np.ndarray:
        if frame_bgr is None or getattr(frame_bgr, "ndim", 0) != 3 or frame_bgr.shape[2] != 3:
            raise InputError("a frame must be a BGR image (height x width x 3)")
        hsv = cv2.cvtColor(frame_bgr, cv2.COLOR_BGR2HSV)
        m = cv2.inRange(hsv, *self.boxes[0])
        for lo, hi in self.boxes[1:]:
            m |= cv2.inRange(hsv, lo, hi)
        # opening removes speckle noise, closing fills pinholes from glare and blur
        m = cv2.morphologyEx(m, cv2.MORPH_OPEN, self.kernel)
        return cv2.morphologyEx(m, cv2.MORPH_CLOSE, self.kernel)

    def detect(self, frame_bgr) -> list:
        """Regions above min_area_px, largest first (only the largest when largest_only)."""
        contours, _ = cv2.findContours(self.mask(frame_bgr), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
        out = []
        for c in contours:
            mom = cv2.moments(c)
            area = mom["m00"]
            if area < max(self.min_area_px, 1e-9):
                continue
            out.append(Region((mom["m10"] / area, mom["m01"] / area), float(area),
                              tuple(int(v) for v in cv2.boundingRect(c)),
                              c.reshape(-1, 2).astype(np.float32)))
        out.sort(key=lambda r: -r.area_px)
        return out[:1] if self.largest_only else out
