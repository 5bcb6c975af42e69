"""`redarm vision calibrate|locate|track`: the camera's calibration to the table, obstacles in one
image, and obstacles frame by frame (one JSON line each) from a camera, a video or images."""
import json
import sys

from ..errors import InputError
from . import emit_json


def add_detect_args(p):
    p.add_argument("--calib", metavar="FILE|thesis", help="calibration JSON (`redarm vision calibrate`), "
                   "or `thesis` for the thesis's own")
    p.add_argument("--hsv", metavar="RANGE", default="red",
                   help="colour: red (default, wraps hue 0/180), green, blue, yellow, or "
                        "H0,S0,V0,H1,S1,V1[;H0,...] in OpenCV's scale (H 0-179)")
    p.add_argument("--min-area", type=float, default=30.0, metavar="PX", help="smallest region kept, px^2 (default 30)")
    p.add_argument("--largest", action="store_true", help="only the largest region (the thesis's way)")


def add_source_args(p):
    g = p.add_mutually_exclusive_group()
    g.add_argument("--camera", type=int, metavar="INDEX", help="a camera (cv2.VideoCapture index)")
    g.add_argument("--video", metavar="FILE", help="a video file")
    g.add_argument("--images", metavar="DIR", help="a folder of images, in name order")
    p.add_argument("--fps", type=float, default=30.0, help="frame rate of an image folder (default 30)")


def make_locator(args, need_calib=True):
    from ..vision.calibration import load_calibration
    from ..vision.detection import Detector, parse_hsv_range
    from ..vision.locate import Locator
    cal = load_calibration(args.calib)
    return Locator(cal, Detector(parse_hsv_range(args.hsv), args.min_area, largest_only=args.largest))


def register(sub):
    p = sub.add_parser("vision", help="camera obstacle detection: calibrate, locate, track",
                       description="Colour obstacle detection calibrated to the table (thesis ch. 4).")
    vs = p.add_subparsers(dest="vision_command", metavar="ACTION")

    c = vs.add_parser("calibrate", help="write a calibration from four image points (given or found)",
                      description="The object at four known table positions; their image points are given "
                                  "(--points) or found in four images (--images), in the order of --world.")
    src = c.add_mutually_exclusive_group(required=True)
    src.add_argument("--points", nargs=4, metavar="X,Y", help="the four image points, px")
    src.add_argument("--from-images", nargs=4, metavar="IMAGE", help="four images, the object at each position")
    src.add_argument("--thesis", action="store_true", help="the thesis's own image points")
    src.add_argument("--camera", type=int, metavar="INDEX",
                     help="interactive: place the object at each position in turn, press Enter, it is found")
    c.add_argument("--world", nargs=4, metavar="X,Y", help="the four table positions, mm "
                   "(default the thesis's 500,400 0,400 0,-400 500,-400)")
    c.add_argument("--hsv", default="red", metavar="RANGE", help="colour of the object (for --from-images)")
    c.add_argument("--min-area", type=float, default=30.0, metavar="PX")
    c.add_argument("-o", "--output", required=True, metavar="FILE", help="where to write the JSON")
    c.add_argument("--json", action="store_true", help="print the calibration as JSON")
    c.set_defaults(func=calibrate)

    lo = vs.add_parser("locate", help="obstacles in one image, in workspace mm")
    lo.add_argument("image", metavar="IMAGE")
    add_detect_args(lo)
    lo.add_argument("--save-annotated", metavar="FILE.png", help="write the annotated view")
    lo.add_argument("--json", action="store_true", help="print JSON")
    lo.set_defaults(func=locate)

    t = vs.add_parser("track", help="obstacles frame by frame: one JSON line per frame",
                      description="Prints one JSON line per frame: obstacles (mm), velocities, appear/disappear events.")
    add_source_args(t)
    add_detect_args(t)
    t.add_argument("--show", action="store_true", help="show the annotated view (needs an OpenCV with a GUI)")
    t.add_argument("--save-annotated", metavar="DIR|FILE", help="PNGs into DIR, or a video FILE (.avi, .mp4)")
    t.add_argument("--max-frames", type=int, default=0, metavar="N", help="stop after N frames (0: all)")
    t.add_argument("--json", action="store_true", help="(the output is always JSON lines)")
    t.set_defaults(func=track)
    p.set_defaults(func=lambda a: (p.print_help(), 2)[1])


def _pairs(items, what):
    out = []
    for s in items:
        try:
            x, y = (float(v) for v in s.split(","))
        except ValueError:
            raise InputError(f"{what}: {s!r} is not X,Y") from None
        out.append((x, y))
    return out


def calibrate(args) -> int:
    from ..vision.calibration import THESIS_IMAGE_PX, THESIS_WORLD_MM, Calibration
    from ..vision.detection import Detector, parse_hsv_range
    from ..vision.sources import read_image
    world = _pairs(args.world, "--world") if args.world else THESIS_WORLD_MM
    if args.thesis:
        pts, how = THESIS_IMAGE_PX, "thesis"
    elif args.points:
        pts, how = _pairs(args.points, "--points"), "given"
    else:
        det = Detector(parse_hsv_range(args.hsv), args.min_area, largest_only=True)
        shots = _camera_shots(args.camera, world) if args.camera is not None else \
            [(path, read_image(path)) for path in args.from_images]
        pts = []
        for name, frame in shots:
            found = det.detect(frame)
            if not found:
                raise InputError(f"no object of the colour {args.hsv} in {name}: cannot calibrate")
            pts.append(found[0].centre_px)
        how = "detected"
    cal = Calibration(pts, world, source=how)
    cal.save(args.output)
    if args.json:
        emit_json(cal.to_dict() | {"output": args.output})
    else:
        print(f"calibration written to {args.output} (image points {how})")
    return 0


def _camera_shots(index, world):
    """One frame per calibration position, taken when the user presses Enter."""
    from ..vision.sources import CameraSource
    shots = []
    with CameraSource(index) as cam:
        frames = cam.frames()
        for i, (x, y) in enumerate(world, start=1):
            try:
                input(f"place the object at position {i}: ({x:g}, {y:g}) mm, then press Enter ")
            except EOFError:
                raise InputError("calibration cancelled (no input)") from None
            for _ in range(3):  # the newest frame, not one the driver kept from before
                _, _, frame = next(frames)
            shots.append((f"the frame of position {i}", frame))
    return shots


def locate(args) -> int:
    from ..vision.annotate import annotate
    from ..vision.sources import read_image
    loc = make_locator(args)
    frame = read_image(args.image)
    found = loc.locate(frame)
    if args.save_annotated:
        import cv2
        if not cv2.imwrite(args.save_annotated, annotate(frame, loc.cal, found)):
            raise InputError(f"cannot write {args.save_annotated}")
    doc = {"image": args.image, "calibration": loc.cal.source, "obstacles": [o.as_dict() for o in found]}
    if args.json:
        emit_json(doc)
    elif not found:
        print("no obstacle found")
    else:
        for o in found:
            print(f"obstacle at ({o.x_mm:.1f}, {o.y_mm:.1f}) mm, side {o.side_mm:.1f} mm")
    return 0


def track(args) -> int:
    from ..vision.annotate import AnnotatedSink, annotate
    from ..vision.sources import open_source
    from ..vision.tracking import Tracker
    loc = make_locator(args)
    tracker = Tracker()
    with open_source(args.camera, args.video, args.images, args.fps) as source:
        sink = AnnotatedSink(args.save_annotated, source.fps, args.show) if (args.save_annotated or args.show) else None
        try:
            for index, t_s, frame in source.frames():
                found = loc.locate(frame)
                events = tracker.update(found, t_s)
                rec = {"frame": index, "t_s": round(t_s, 4),
                       "obstacles": [t.as_dict() for t in tracker.visible()], "events": events}
                sys.stdout.write(json.dumps(rec) + "\n")
                sys.stdout.flush()
                if sink:
                    sink.write(annotate(frame, loc.cal, found, text=f"frame {index}"))
                if args.max_frames and index + 1 >= args.max_frames:
                    break
        finally:
            if sink:
                sink.close()
    return 0
