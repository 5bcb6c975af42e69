"""From a frame to obstacles on the table: detection, then each region's outline mapped to mm.

The outline is mapped point by point (camera px -> top view -> eq. 4.4-4.5), and the centre
is the area centroid of the mapped polygon: a perspective maps straight edges to straight
edges, so this is the centre of the footprint itself, where the image centroid would be
pulled towards the camera. The footprint side is the larger side of the mapped outline's bounding box
(the planners take obstacles as axis-aligned squares).
"""
from dataclasses import dataclass

import cv2
import numpy as np

from .calibration import Calibration
from .detection import Detector, Region


@dataclass
class Obstacle:
    x_mm: float
    y_mm: float
    side_mm: float
    width_mm: float
    depth_mm: float
    area_mm2: float
    image_px: tuple
    top_px: tuple
    inside: bool  # within the calibrated quadrilateral
    region: Region = None

    def as_dict(self) -> dict:
        return {"x_mm": round(self.x_mm, 2), "y_mm": round(self.y_mm, 2), "side_mm": round(self.side_mm, 2),
                "width_mm": round(self.width_mm, 2), "depth_mm": round(self.depth_mm, 2),
                "area_mm2": round(self.area_mm2, 1),
                "image_px": [round(v, 2) for v in self.image_px], "top_px": [round(v, 2) for v in self.top_px],
                "inside_calibration": self.inside}


class Locator:
    def __init__(self, calibration: Calibration, detector: Detector = None):
        self.cal = calibration
        self.detector = detector or Detector()

    def obstacle(self, region: Region) -> Obstacle:
        poly = self.cal.image_to_world(region.contour)
        m = cv2.moments(poly.astype(np.float32))
        if abs(m["m00"]) > 1e-9:
            cx, cy = m["m10"] / m["m00"], m["m01"] / m["m00"]
        else:  # a sliver: fall back to the mean of its outline
            cx, cy = poly.mean(0)
        # the contour runs through boundary pixel centres, and the threshold keeps edge pixels a
        # little more than half covered: the two offsets cancel (within 1 mm on rendered frames)
        w = float(np.ptp(poly[:, 0]))
        d = float(np.ptp(poly[:, 1]))
        top = self.cal.world_to_top([[cx, cy]])[0]
        W, H = self.cal.top_size
        inside = bool(-0.5 <= top[0] <= W - 0.5 and -0.5 <= top[1] <= H - 0.5)
        return Obstacle(float(cx), float(cy), float(max(w, d)), w, d, float(abs(m["m00"])),
                        tuple(float(v) for v in region.centre_px), tuple(float(v) for v in top), inside, region)

    def locate(self, frame_bgr) -> list:
        """Obstacles of one frame, largest first."""
        return [self.obstacle(r) for r in self.detector.detect(frame_bgr)]
