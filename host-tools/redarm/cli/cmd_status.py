"""`redarm status PORT`: the robot's status line (`?`), once or continuously."""
import json
import sys
import time

from ..client.cliargs import add_port_options, open_arm
from ..client.reports import Status
from . import emit_json


def register(sub):
    p = sub.add_parser("status", help="print the robot's status (state, pose, joints, free slots)",
                       description="Ask the robot for its status line with the real-time `?` byte and "
                                   "print it; --watch repeats until Ctrl-C.")
    add_port_options(p)
    p.add_argument("--json", action="store_true", help="print JSON (with --watch: one object per line)")
    p.add_argument("--watch", nargs="?", type=float, const=0.5, default=None, metavar="S",
                   help="repeat every S seconds (default 0.5) until Ctrl-C")
    p.set_defaults(func=run)


def _text(s: Status) -> str:
    def f(v):
        return "-" if v is None else f"{v:.2f}"
    joints = " ".join(f(v) for v in s.joints_deg)
    extra = "".join(f" {k}:{v}" for k, v in s.extra.items())
    return (f"{s.state:8s} x={f(s.x)} y={f(s.y)} z={f(s.z)} r={f(s.r)} mm/deg  joints={joints} deg  "
            f"type={s.type or '-'} gripper={f(s.g)}% free={s.free_slots if s.free_slots is not None else '-'}{extra}")


def run(args) -> int:
    with open_arm(args) as arm:
        if args.watch is None:
            s = arm.status()
            if args.json:
                emit_json(s.as_dict())
            else:
                print(_text(s))
            return 0
        period = max(0.1, args.watch)  # GRBL's advice: status at 5-10 Hz at most
        try:
            while True:
                start = time.monotonic()
                s = arm.status()
                if args.json:
                    print(json.dumps(dict(s.as_dict(), t_s=round(time.time(), 3))), flush=True)
                else:
                    print(_text(s), flush=True)
                time.sleep(max(0.0, period - (time.monotonic() - start)))
        except KeyboardInterrupt:
            sys.stdout.flush()
            return 0
