"""The robot for scripts (`with connect(port) as arm: arm.move_to(...)`): one method per action."""
import math
import queue

from ..errors import RedarmError
from .errors import CommandInvalid, RobotError
from .link import Link
from .program import Program, check_lines
from .reports import Info, Pose, Reach, Status
from .streaming import Exchange

class Arm:
    """A connected redarm. Every method raises a `RedarmError` subclass on failure; moves return
    when the kernel has queued them (pass `wait=True`, or call `wait()`, to wait for the end)."""

    def __init__(self, link: Link):
        self.link = link
        self.table = link.table
        self.kernel_info = None  # M115 at connect (an `Info`)

    # -- context and events ------------------------------------------------------------------
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def close(self):
        self.link.close()

    @property
    def port(self):
        return self.link.transport.port

    def on_event(self, callback):
        """Call `callback(item)` from the reader thread for every `@...` event (a `framing.Event`)
        and every line that comes while no command waits. Keep it short; do not call the arm."""
        self.link.listeners.append(callback)
        return callback

    def next_event(self, timeout_s=None):
        """The next unsolicited item (an `Event` or stray line), or None after timeout_s."""
        try:
            return self.link.events.get(timeout=timeout_s)
        except queue.Empty:
            return None

    # -- raw lines ---------------------------------------------------------------------------
    def send(self, line, timeout_s=None):
        """Send one line (checked against protocol.json first) and return its `Reply` (with the
        data lines before it in `.data`). Raises RobotError on `error:`."""
        text = self.link.prepare(line)
        if text is None:
            raise CommandInvalid("nothing to send", line=line)
        ex = Exchange(self.link, [text], window=1)
        if timeout_s is not None:
            ex.timeouts_s = [timeout_s]
        return ex.run().replies[0]

    def check(self, lines, source=None, progress=None):
        """Run `lines` through the kernel's check mode (M2303): every move is solved (IK, limits,
        type changes) in order but nothing moves. Raises RobotError naming the first bad line."""
        from .verbs import check_mode_codes
        mode = check_mode_codes(self.table)
        if mode is None:
            raise CommandInvalid("this kernel's table has no check mode")
        on, off, codes = mode
        program = self._program(lines, source)
        keep = [(c, n) for c, n in zip(program.commands, program.linenos) if c.split()[0] in codes]
        if hasattr(progress, "reset"):
            progress.reset(total=len(keep))  # a tqdm bar: only the moves go through check mode
        ex = Exchange(self.link, [c for c, _ in keep], sources=[n for _, n in keep],
                      source_name=source, keep_replies=False, halt_events=True,
                      on_ack=_progress_hook(progress, len(keep)))
        self.send(on)
        try:
            result = ex.run()
        except RobotError as exc:
            exc.args = (f"{exc} (found in the kernel's check mode: nothing moved)",)
            self._leave_check(off)
            raise
        except BaseException:
            self._leave_check(off)
            raise
        self.send(off)
        return result

    def _leave_check(self, off):
        try:
            self.send(off)
        except RedarmError:
            pass  # the first failure is the one to report

    def _program(self, lines, source):
        if isinstance(lines, str):
            lines = lines.splitlines()
        return lines if isinstance(lines, Program) else check_lines(lines, self.table, source=source)

    def stream(self, lines, progress=None, halt_on_error=False, window=None, source=None):
        """Send many lines, windowed by the kernel's free slots. Every line is checked before the
        first is sent. `progress` is a tqdm bar (updated per acknowledged line) or a callable
        `progress(done, total)`. Stops at the first error and raises it as RobotError (with
        `halt_on_error` it also sends `!`). Ctrl-C stops the arm. Returns a StreamResult.
        `lines` is an iterable of strings (an open file works) or a `program.Program`."""
        program = self._program(lines, source)
        commands, sources = program.commands, program.linenos
        if self.link.numbered:
            for cmd, lineno in zip(commands, sources):
                self.link.prepare(cmd, lineno=lineno, source=source)  # M110 would break numbering
        on_ack = _progress_hook(progress, len(commands))
        ex = Exchange(self.link, commands, sources=sources, source_name=source, window=window,
                      on_ack=on_ack, halt_on_error=halt_on_error, keep_replies=False, halt_events=True)
        try:
            return ex.run()
        except KeyboardInterrupt:
            self.stop()
            raise

    # -- motion ------------------------------------------------------------------------------
    def move_to(self, x, y, z=None, r=None, type=None, speed=None, linear=False, wait=False):
        """Move the tool to (x, y) mm, optionally z mm and orientation r deg (phi about Z).
        `linear` follows the straight line (G1); `type` asks for a solution type (RR/RL/LR/LL);
        `speed` is the F word (the kernel's unit, see docs/protocol.md)."""
        words = [("X", x), ("Y", y), ("Z", z), ("R", r), ("F", speed)]
        line = self._motion("G1" if linear else "G0", words, type)
        return self._send_move(line, wait)

    def move_joints(self, a=None, b=None, c=None, d=None, speed=None, linear=False, wait=False):
        """Move in joint space to theta1..theta4 = a, b, c, d degrees (omitted joints stay)."""
        words = [("A", a), ("B", b), ("C", c), ("D", d), ("F", speed)]
        if all(v is None for v in (a, b, c, d)):
            raise CommandInvalid("move_joints needs at least one of a, b, c, d")
        return self._send_move(self._motion("G1" if linear else "G0", words, None), wait)

    def move_z(self, z, speed=None, wait=False):
        """Move the Z stage to z mm."""
        return self._send_move(self._motion("G0", [("Z", z), ("F", speed)], None), wait)

    def home(self, wait=False):
        """Every joint to 0, Z and the gripper to their home (G28)."""
        return self._send_move("G28", wait)

    def reachable(self, x, y, r=None, type=None) -> Reach:
        """Ask the kernel (M2301, nothing moves) whether a G0 could reach (x, y) [with
        orientation r, of a type], and with which joints. Unreachable is an answer, not an error."""
        parts = ["M2301", f"X{_fmt(x, 'x')}", f"Y{_fmt(y, 'y')}"]
        if r is not None:
            parts.append(f"R{_fmt(r, 'r')}")
        if type is not None:
            parts.append(self._verbs().type_word("M2301", type))
        try:
            reply = self.send(" ".join(parts))
        except RobotError as exc:
            if exc.name in ("unreachable", "joint_limits", "wrong_type", "orientation"):
                return Reach(reachable=False, error=exc.name)
            raise
        return Reach.parse(reply.tokens)

    def wait(self, timeout_s=None):
        """Block until every queued move is done (M400)."""
        return self.send("M400", timeout_s=timeout_s)

    def dwell(self, ms):
        return self.send(f"G4 P{_fmt(ms, 'ms')}")

    def stop(self):
        """Stop at once (`!`): motion ends, servos hold, the queue is cleared."""
        self.link.realtime("!")

    def reset(self):
        """Leave the stopped state after `stop()` or M112 (M999)."""
        return self.send("M999")

    def emergency_stop(self):
        return self.send("M112")

    def motors(self, on=True):
        """Servo torque on (M17) or off (M18)."""
        return self.send("M17" if on else "M18")

    def motors_on(self):
        return self.motors(True)

    def motors_off(self):
        return self.motors(False)

    def gripper(self, percent):
        """Open the gripper to `percent` (0 closed, 100 open)."""
        return self.send(self._verbs().gripper(percent))

    def gripper_open(self):
        return self.gripper(100)

    def gripper_close(self):
        return self.gripper(0)

    # -- reports -----------------------------------------------------------------------------
    def pose(self) -> Pose:
        """The current pose and joints (M114)."""
        reply = self.send("M114")
        return Pose.parse(reply.data, reply.tokens)

    def status(self, timeout_s=None) -> Status:
        """The status line (`?`), parsed."""
        return Status.parse(self.link.wait_status(timeout_s))

    def info(self) -> Info:
        reply = self.send("M115")
        return Info.parse(reply.data, reply.tokens)

    # -- helpers -----------------------------------------------------------------------------
    def _motion(self, code, words, type_):
        parts = [code] + [f"{k}{_fmt(v, k)}" for k, v in words if v is not None]
        if type_ is not None:
            parts.append(self._verbs().type_word(code, type_))
        return " ".join(parts)

    def _send_move(self, line, wait):
        reply = self.send(line)
        if wait:
            self.wait()
        return reply

    def _verbs(self):
        from .verbs import Verbs
        return Verbs(self.table)


def _progress_hook(progress, total):
    """on_ack for an Exchange: a tqdm-like bar (`update`) or a callable(done, total)."""
    if progress is None:
        return None
    seen = set()  # a line counted once, even if recovery settles it twice

    def on_ack(idx, reply):
        if idx in seen:
            return
        seen.add(idx)
        if hasattr(progress, "update"):
            progress.update(1)
        else:
            progress(len(seen), total)
    return on_ack


def _fmt(value, name):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise CommandInvalid(f"{name}={value!r} is not a number") from None
    if not math.isfinite(v):
        raise CommandInvalid(f"{name}={value!r} is not a finite number")
    text = f"{v:.3f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text
