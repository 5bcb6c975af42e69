"""`redarm follow PORT`: follow a trajectory on the robot, replanning live around the obstacles a
calibrated camera sees (thesis ch. 4, "Real time obstacle avoidance")."""
import json
import sys
from pathlib import Path

import numpy as np

from ..errors import InputError
from . import emit_json
from .cmd_vision import add_detect_args, add_source_args, make_locator


def register(sub):
    p = sub.add_parser("follow", help="follow a trajectory, replanning around obstacles the camera sees",
                       description="One frame, one decision, one joint move: the dynamic replanner (redarm.planners) "
                                   "on the tracked obstacles; the arm returns to the trajectory as soon as it is free. "
                                   "Prints one JSON line per frame; the arm is stopped when the loop cannot see.")
    p.add_argument("port", metavar="PORT", help="the robot: a serial device, a pty (redarm sim), socket://host:port")
    p.add_argument("--trajectory", default="thesis", metavar="thesis|FILE",
                   help="thesis (eq. 4.3) or a JSON file: a list of [theta1, theta2, theta3] in degrees")
    p.add_argument("--points", type=int, default=51, help="points of the thesis trajectory (default 51)")
    add_source_args(p)
    add_detect_args(p)
    p.add_argument("--resolution", type=float, default=10.0, metavar="MM", help="replanner grid (default 10 mm)")
    p.add_argument("--samples", type=int, default=24, help="link-3 orientations per cell (default 24)")
    p.add_argument("--reaction-time", type=float, default=0.2, metavar="S",
                   help="obstacle margin per mm/s of its speed (default 0.2 s)")
    p.add_argument("--clearance", type=float, default=5.0, metavar="MM", help="fixed margin (default 5 mm)")
    p.add_argument("--max-obstacles", type=int, default=6, help="more regions: frame not trusted (default 6)")
    p.add_argument("--hold-missed", type=int, default=5, metavar="FRAMES",
                   help="an obstacle no longer seen still blocks for this many frames (the arm may hide it; default 5)")
    p.add_argument("--show", action="store_true", help="show the annotated view (needs an OpenCV with a GUI)")
    p.add_argument("--save-annotated", metavar="DIR|FILE", help="PNGs into DIR, or a video FILE")
    p.add_argument("--json", action="store_true", help="end with the summary as JSON")
    p.set_defaults(func=run)


def load_trajectory(spec, points):
    from ..planners.scenario import thesis_trajectory
    if spec == "thesis":
        return thesis_trajectory(points)
    try:
        q = np.radians(np.asarray(json.loads(Path(spec).read_text()), dtype=float))
    except OSError as exc:
        raise InputError(f"cannot read the trajectory {spec}: {exc.strerror}") from None
    except (ValueError, TypeError):
        raise InputError(f"the trajectory {spec} must be JSON: a list of [theta1, theta2, theta3] in degrees") from None
    if q.ndim != 2 or q.shape[1] not in (3, 4) or len(q) < 2 or not np.all(np.isfinite(q)):
        raise InputError(f"the trajectory {spec} needs at least 2 rows of 3 finite joint angles (degrees)")
    return q[:, :3]


def run(args) -> int:
    from .. import client
    from ..arm import default_arm
    from ..kinematics import within_limits
    from ..planners.dynamic import DynamicPlanner
    from ..vision.annotate import AnnotatedSink
    from ..vision.follow import FollowConfig, FollowLoop
    from ..vision.sources import open_source
    from ..vision.tracking import Tracker

    if args.hold_missed < 0 or args.max_obstacles < 1:
        raise InputError("--hold-missed must be >= 0 and --max-obstacles >= 1")
    arm = default_arm()
    traj = load_trajectory(args.trajectory, args.points)
    if not np.all(within_limits(np.concatenate([traj, np.zeros((len(traj), 1))], 1), arm)):
        raise InputError("the trajectory leaves the joint limits")
    locator = make_locator(args)

    def emit(rec):
        sys.stdout.write(json.dumps(rec) + "\n")
        sys.stdout.flush()

    with open_source(args.camera, args.video, args.images, args.fps) as source:
        planner = DynamicPlanner(traj, arm, resolution_mm=args.resolution, samples=args.samples,
                                 reaction_time_s=args.reaction_time, clearance_mm=args.clearance)
        sink = AnnotatedSink(args.save_annotated, source.fps, args.show) if (args.save_annotated or args.show) else None
        try:
            with client.connect(args.port) as robot:
                loop = FollowLoop(planner, locator, Tracker(max_missed=args.hold_missed), robot,
                                  FollowConfig(max_obstacles=args.max_obstacles), sink=sink, emit=emit)
                loop.start()
                summary = loop.run(source)
        finally:
            if sink:
                sink.close()
    if args.json:
        emit_json(summary)
    else:
        print(f"goal reached after {summary['frames']} frames, {summary['replans']} replans", file=sys.stderr)
    return 0
