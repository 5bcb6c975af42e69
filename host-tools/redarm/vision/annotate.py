"""The annotated view of thesis Fig. 4.19: the camera frame with a yellow circle on each detected
obstacle, and the 500 x 800 top view beside it (with the trajectory, the blocked part, the
replanned path and the arm when a follow loop draws them). Saved as PNGs or shown."""
from pathlib import Path

import cv2
import numpy as np

from ..errors import InputError

YELLOW, BLUE, GREEN, RED, WHITE = (0, 255, 255), (255, 120, 0), (0, 200, 0), (0, 0, 255), (255, 255, 255)


def _pts(cal, xy_mm):
    return np.round(cal.world_to_top(xy_mm)).astype(np.int32)


def annotate(frame, cal, obstacles, overlay=None, text=None) -> np.ndarray:
    """One side-by-side BGR image. overlay: optional dict with 'desired', 'blocked', 'plan'
    (lists of tool points, mm) and 'arm' (joint points, mm)."""
    cam = frame.copy()
    quad = np.round(cal.image_points).astype(np.int32)
    cv2.polylines(cam, [quad], True, WHITE, 1, cv2.LINE_AA)
    top = cal.warp_top(frame)
    for o in obstacles:
        r = int(max(6, 0.6 * max(o.region.bbox_px[2:]))) if o.region is not None else 10
        c = tuple(int(round(v)) for v in o.image_px)
        cv2.circle(cam, c, r, YELLOW, 2, cv2.LINE_AA)
        cv2.putText(cam, f"({o.x_mm:.0f}, {o.y_mm:.0f}) mm", (c[0] + r + 3, c[1] + 4),
                    cv2.FONT_HERSHEY_SIMPLEX, 0.4, YELLOW, 1, cv2.LINE_AA)
        t = tuple(int(round(v)) for v in o.top_px)
        cv2.circle(top, t, int(max(8, o.side_mm * 0.75)), BLUE, 2, cv2.LINE_AA)
    if overlay:
        for key, colour, width in (("desired", BLUE, 2), ("blocked", RED, 4), ("plan", GREEN, 2)):
            pts = overlay.get(key)
            if pts is not None and len(pts) > 1:
                cv2.polylines(top, [_pts(cal, pts)], False, colour, width, cv2.LINE_AA)
        if overlay.get("arm") is not None:
            cv2.polylines(top, [_pts(cal, overlay["arm"])], False, WHITE, 3, cv2.LINE_AA)
    h = cam.shape[0]
    scale = h / top.shape[0]
    top = cv2.resize(top, (max(1, int(round(top.shape[1] * scale))), h), interpolation=cv2.INTER_AREA)
    out = np.concatenate([cam, np.full((h, 4, 3), 40, np.uint8), top], axis=1)
    if text:
        cv2.putText(out, text, (6, h - 8), cv2.FONT_HERSHEY_SIMPLEX, 0.45, WHITE, 1, cv2.LINE_AA)
    return out


class AnnotatedSink:
    """Writes annotated frames: a folder of PNGs (DIR or DIR/) or one video (FILE.avi/.mp4)."""

    def __init__(self, target, fps=10.0, show=False):
        self.target, self.fps, self.show = (Path(target) if target else None), float(fps), bool(show)
        self.writer, self.count = None, 0
        if self.show:
            try:
                cv2.namedWindow("redarm vision")
            except cv2.error:
                raise InputError("--show needs an OpenCV build with a GUI (this one is headless); "
                                 "use --save-annotated DIR instead") from None
        if self.target is not None and self.target.suffix.lower() not in (".avi", ".mp4", ".mkv"):
            try:
                self.target.mkdir(parents=True, exist_ok=True)
            except OSError as exc:
                raise InputError(f"cannot create {self.target}: {exc.strerror}") from None

    def write(self, image):
        if self.target is not None:
            if self.target.suffix.lower() in (".avi", ".mp4", ".mkv"):
                if self.writer is None:
                    self.target.parent.mkdir(parents=True, exist_ok=True)
                    fourcc = cv2.VideoWriter_fourcc(*("mp4v" if self.target.suffix.lower() == ".mp4" else "MJPG"))
                    self.writer = cv2.VideoWriter(str(self.target), fourcc, self.fps, image.shape[1::-1])
                    if not self.writer.isOpened():
                        raise InputError(f"cannot write a video to {self.target}")
                self.writer.write(image)
            elif not cv2.imwrite(str(self.target / f"frame_{self.count:05d}.png"), image,
                                 [cv2.IMWRITE_PNG_COMPRESSION, 1]):
                raise InputError(f"cannot write into {self.target}")
        if self.show:
            try:
                cv2.imshow("redarm vision", image)
                cv2.waitKey(1)
            except cv2.error:
                self.show = False  # the window went away (display closed): keep saving
        self.count += 1

    def close(self):
        if self.writer is not None:
            self.writer.release()
            self.writer = None
