"""Where frames come from: a camera (cv2.VideoCapture index), a video file, a folder of images.

Each source yields (index, t_s, frame). A video's or folder's time is its frame number over
its frame rate (so a recording replays at the speed it was taken); a camera's is the wall
clock. A camera that cannot be opened, or stops delivering frames, raises SourceLost, so a
loop driving the arm can stop it; the end of a file is a normal end.
"""
import time
from pathlib import Path

import cv2

from ..errors import RedarmError, InputError

IMAGE_EXT = {".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".webp"}


class SourceLost(RedarmError):
    """The camera or file stopped delivering frames before its end."""


class Source:
    name = "source"
    fps = 30.0

    def frames(self):
        raise NotImplementedError

    def close(self):
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class CameraSource(Source):
    def __init__(self, index=0, retries=5):
        self.name = f"camera {index}"
        self.cap = cv2.VideoCapture(int(index))
        if not self.cap.isOpened():
            self.cap.release()
            raise SourceLost(f"no camera at index {index} (cv2.VideoCapture could not open it)")
        self.cap.set(cv2.CAP_PROP_BUFFERSIZE, 1)  # the newest frame, not a queue of old ones
        self.fps = self.cap.get(cv2.CAP_PROP_FPS) or 30.0
        self.retries = int(retries)

    def frames(self):
        i, misses, t0 = 0, 0, time.monotonic()
        while True:
            ok, frame = self.cap.read()
            if not ok or frame is None:
                misses += 1
                if misses > self.retries:
                    raise SourceLost(f"{self.name} stopped delivering frames (after {i} frames)")
                time.sleep(0.02)
                continue
            misses = 0
            yield i, time.monotonic() - t0, frame
            i += 1

    def close(self):
        self.cap.release()


class VideoSource(Source):
    def __init__(self, path):
        self.path = Path(path)
        self.name = str(path)
        if not self.path.is_file():
            raise InputError(f"no video file {path}")
        self.cap = cv2.VideoCapture(str(self.path))
        if not self.cap.isOpened():
            self.cap.release()
            raise InputError(f"cannot read the video {path} (not a video OpenCV can decode)")
        fps = self.cap.get(cv2.CAP_PROP_FPS)
        self.fps = fps if fps and fps > 0 and fps < 1000 else 30.0
        self.count = int(self.cap.get(cv2.CAP_PROP_FRAME_COUNT) or 0)

    def frames(self):
        i = 0
        while True:
            ok, frame = self.cap.read()
            if not ok or frame is None:
                if i == 0:
                    raise InputError(f"the video {self.path} holds no frame OpenCV can decode")
                if self.count and i < self.count - 1:
                    raise SourceLost(f"the video {self.path} broke off at frame {i} of {self.count}")
                return
            yield i, i / self.fps, frame
            i += 1

    def close(self):
        self.cap.release()


class ImageFolderSource(Source):
    def __init__(self, folder, fps=30.0):
        self.folder = Path(folder)
        self.name = str(folder)
        if not self.folder.is_dir():
            raise InputError(f"no image folder {folder}")
        self.files = sorted(p for p in self.folder.iterdir() if p.suffix.lower() in IMAGE_EXT)
        if not self.files:
            raise InputError(f"the folder {folder} holds no images ({', '.join(sorted(IMAGE_EXT))})")
        if not (fps > 0):
            raise InputError("the frame rate must be > 0")
        self.fps = float(fps)

    def frames(self):
        for i, p in enumerate(self.files):
            frame = cv2.imread(str(p), cv2.IMREAD_COLOR)
            if frame is None:
                raise InputError(f"cannot read the image {p}")
            yield i, i / self.fps, frame


def read_image(path):
    frame = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if frame is None:
        raise InputError(f"cannot read the image {path} (missing, or not an image OpenCV can decode)")
    return frame


def open_source(camera=None, video=None, images=None, fps=30.0) -> Source:
    given = [v is not None for v in (camera, video, images)]
    if sum(given) != 1:
        raise InputError("give exactly one frame source: --camera INDEX, --video FILE or --images DIR")
    if camera is not None:
        return CameraSource(camera)
    if video is not None:
        return VideoSource(video)
    return ImageFolderSource(images, fps)
