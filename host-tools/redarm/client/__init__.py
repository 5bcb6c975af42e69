"""The host's client for the redarm kernel: a Python API for scripts and the engine behind
`redarm term/send/run/status`.

    import redarm.client

    with redarm.client.connect("/dev/ttyACM0") as arm:     # or a pty, or "socket://host:port"
        arm.motors_on()
        arm.move_to(200, 50, z=30, r=0, type="RR")          # G0: mm and degrees
        arm.move_to(220, 0, linear=True, speed=3000)        # G1 F3000 (mm/min): along the line
        arm.move_joints(a=10, b=20, c=-30, d=0)             # G0 A.. B.. C.. D.. in degrees
        arm.wait()                                          # M400: until the queue is empty
        print(arm.pose())                                   # M114 -> Pose(x, y, z, r, a..d, type)
        print(arm.status().state)                           # `?` -> Status(state, ..., free_slots)
        arm.check(open("job.gcode"))                        # M2303: every target solved, nothing moves
        arm.stream(open("job.gcode"), progress=tqdm_bar)    # windowed by the kernel's free slots
        arm.reachable(250, 50, type="LL")                   # M2301 -> Reach(reachable, types, joints_deg)
        arm.gripper(50); arm.move_z(10); arm.home()         # M280 P1 S50, G0 Z10, G28
        arm.stop(); arm.reset()                             # `!` stops at once; M999 clears it

Every line is checked against the kernel's table (docs/protocol.json) before it is sent, and a
whole stream before its first line. Lines go out numbered with a checksum (`N<n> ...*<xor>`);
the client re-sends from the line the kernel names, and asks again after a timeout. Events
(`@...` lines) never mix with replies: `arm.on_event(fn)` or `arm.next_event()`.

Failures are `redarm.errors.RedarmError` subclasses from `redarm.client.errors` (also
`redarm.client.RedarmError`): PortError, PortDisconnected, ReplyTimeout, NotResponding,
RobotError (code, name, text, line), RobotHalted (a @fault/@error/@stop/@boot during a stream),
ProtocolViolation, CommandInvalid, TableError. See docs/python-api.md.
"""
from ..errors import RedarmError
from .errors import (CommandInvalid, NotResponding, PortDisconnected, PortError, ProtocolViolation,
                     ReplyTimeout, RobotError, RobotHalted, TableError)
from .framing import Data, Event, Reply
from .reports import Info, Pose, Reach, Status
from .robot import Arm
from .session import connect
from .streaming import StreamResult
from .table import Table

__all__ = ["RedarmError", "connect", "Arm", "Pose", "Status", "Info", "Reach", "Reply", "Event", "Data", "StreamResult",
           "Table", "PortError", "PortDisconnected", "ReplyTimeout", "NotResponding", "RobotError",
           "ProtocolViolation", "CommandInvalid", "TableError", "RobotHalted"]
