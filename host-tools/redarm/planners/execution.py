"""Shared execution pieces: time estimates, G-code for a joint plan, and sending it whole or not at all.

A plan is a sequence of joint configurations (radians, theta1..theta3 or ..theta4) executed
as synchronised joint moves (thesis: "a simultaneous movement of all joint coordinates of
equal duration"), with optional stop points (indices after which the arm must come to rest).
"""
import numpy as np

from ..errors import InputError, RedarmError
from ..kinematics import within_limits

WORDS = "ABCD"


def _q4(q) -> np.ndarray:
    q = np.atleast_2d(np.asarray(q, dtype=float))
    if q.shape[-1] == 3:
        q = np.concatenate([q, np.zeros((len(q), 1))], axis=1)
    return q


def segment_times_s(q, arm) -> np.ndarray:
    """(N-1,) duration of each synchronised move: the slowest joint at its speed limit sets it."""
    q = _q4(q)
    if len(q) < 2:
        return np.zeros(0)
    return (np.abs(np.diff(q, axis=0)) / arm.max_speed_rad_s).max(axis=1)


def cumulative_time_s(q, arm, stops=(), stop_s=0.2) -> np.ndarray:
    """(N,) time at which each point is reached; each stop (1-based index of the point the
    arm halts at) costs stop_s more: the deceleration and re-acceleration a cruise avoids."""
    seg = segment_times_s(q, arm)
    extra = np.zeros_like(seg)
    for i in stops:
        if 1 <= i <= len(seg):
            extra[i - 1] += stop_s
    return np.concatenate([[0.0], np.cumsum(seg + extra)])


def validate_plan(q, arm) -> np.ndarray:
    """The plan as (N, 4) radians if every configuration is finite and within the limits."""
    q = _q4(q)
    if len(q) == 0:
        raise InputError("the plan is empty: nothing to execute")
    if not np.all(np.isfinite(q)):
        raise InputError("the plan holds a non-finite joint angle; nothing sent")
    bad = np.flatnonzero(~within_limits(q, arm))
    if len(bad):
        raise InputError(f"plan point {bad[0] + 1} is outside the joint limits; nothing sent")
    return q


def gcode_lines(q, arm, stops=(), comment=None) -> list:
    """G0 A.. B.. C.. D.. (degrees) per point; M400 after each stop point so the arm halts there."""
    q = validate_plan(q, arm)
    lines = [f"; {comment}"] if comment else []
    stops = set(stops)
    for i, row in enumerate(np.degrees(q), start=1):
        lines.append("G0 " + " ".join(f"{w}{v:.3f}" for w, v in zip(WORDS, row)))
        if i in stops:
            lines.append(f"M400 ; stop at point {i}: solution type change")
    return lines


def write_gcode(path, lines) -> None:
    try:
        with open(path, "w") as fh:
            fh.write("\n".join(lines) + "\n")
    except OSError as exc:
        raise InputError(f"cannot write G-code to {path}: {exc.strerror}") from None


def strip_comments(lines) -> list:
    out = []
    for ln in lines:
        ln = ln.split(";", 1)[0].strip()
        if ln:
            out.append(ln)
    return out


def send_plan(port: str, lines, motors_on: bool = False) -> dict:
    """Stream validated G-code to a robot through redarm.client. The plan was validated whole
    before this is called (limits, finite numbers); the kernel's check mode (M2303, when it has
    one) then solves every line before the first moves, so a plan is never half-sent."""
    try:
        from .. import client  # the client area's package (connect, check, stream, wait)
    except ImportError:
        client = None
    if client is None or not hasattr(client, "connect"):
        raise RedarmError("--send needs redarm.client, which is not installed: "
                          "write the plan with --gcode FILE and send it with `redarm run`")
    from tqdm import tqdm

    body = strip_comments(lines)
    with client.connect(port) as robot:
        try:
            robot.check(body)
        except client.CommandInvalid:
            pass  # a kernel without check mode: the client still checks every line first
        if motors_on:
            robot.motors_on()
        with tqdm(total=len(body), unit="line", desc="sending", leave=False, disable=None) as bar:
            robot.stream(body, progress=bar)
        robot.wait()
    return {"port": port, "lines_sent": len(body)}
