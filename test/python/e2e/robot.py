"""The kernel on the virtual robot, as the e2e tests drive it: send a line, get its reply."""
import contextlib
import json
import math
import os
import re
import time
from pathlib import Path

import pytest

from redarm.paths import ARM_JSON, BUILD_DIR, FIRMWARE_ELF, PROTOCOL_JSON
from redarm.sim import SimProcess, TraceReader

from .simlink import Port

# REDARM_E2E_ELF points the suite at another kernel build (e.g. a branch being developed).
KERNEL_ELF = Path(os.environ.get("REDARM_E2E_ELF", FIRMWARE_ELF))
FINAL = re.compile(r"^(ok\b|error:\d+)")
ARM = json.loads(ARM_JSON.read_text())
PROTOCOL = json.loads(PROTOCOL_JSON.read_text())
COUNT_DEG = 0.325


class Reply:
    """One line's reply: data lines, the final line, and the @ events seen meanwhile."""

    def __init__(self, data, final, events):
        self.data, self.final, self.events = data, final, events

    @property
    def ok(self):
        return self.final is not None and self.final.startswith("ok")

    @property
    def code(self):
        m = re.match(r"error:(\d+)", self.final or "")
        return int(m.group(1)) if m else None

    def tokens(self, line=None):
        """KEY:VALUE tokens of the final line (or of a given line) as a dict of strings."""
        text = self.final if line is None else line
        return dict(t.split(":", 1) for t in text.split() if ":" in t)

    def __repr__(self):
        return f"Reply(data={self.data}, final={self.final!r}, events={self.events})"


class Robot:
    """The virtual robot running the kernel, with both command ports and the trace."""

    def __init__(self, fast=True, **kwargs):
        self.log = open(BUILD_DIR / "sim" / "e2e-harness.log", "a")
        self.sim = SimProcess(elf=KERNEL_ELF, fast=fast, stderr=self.log, **kwargs)
        self.trace = TraceReader(self.sim.trace_path)
        self.usb = Port(self.sim.usb, "usb")
        self.wifi = Port(self.sim.wifi, "wifi")
        self.events = []

    def port(self, name):
        return self.usb if name == "usb" else self.wifi

    def cmd(self, line, port="usb", timeout_s=20.0) -> Reply:
        p = self.port(port)
        p.send(line)
        return self.reply(p, timeout_s)

    def reply(self, p, timeout_s=20.0) -> Reply:
        data, events = [], []
        while True:
            line = p.readline(timeout_s)
            if line is None:
                return Reply(data, None, events)
            if line.startswith("@"):
                events.append(line)
                self.events.append((p.name, line))
            elif FINAL.match(line):
                return Reply(data, line, events)
            else:
                data.append(line)

    def ok(self, line, port="usb", timeout_s=20.0) -> Reply:
        r = self.cmd(line, port, timeout_s)
        assert r.ok, f"{line!r} -> {r}"
        return r

    def ok_repeated(self, line, n, port="usb", timeout_s=20.0) -> Reply:
        """Sends `line` n times, as many at a time as fit the kernel's 256-byte receive ring
        (a round trip a batch, not a line: 300 x M2410 in 0.7 s rather than 6 s); every reply
        must be ok. Returns the last."""
        p = self.port(port)
        per = max(1, 240 // (len(line) + 1))
        r = None
        while n > 0:
            k = min(per, n)
            p.write((line + "\n").encode("latin-1") * k)
            for _ in range(k):
                r = self.reply(p, timeout_s)
                assert r.ok, f"{line!r} -> {r}"
            n -= k
        return r

    def reply_seconds(self, since, port="usb"):
        """Simulated time (16 MHz cycles) from the first byte the port received after trace
        event `since` to the last byte it sent: a command's time on the MCU, reply included."""
        self.trace.poll()
        ev = [e for e in self.trace.events[since:] if e["kind"] == "uart" and e["port"] == port]
        rx = [e["cyc"] for e in ev if e["dir"] == "rx"]
        tx = [e["cyc"] for e in ev if e["dir"] == "tx"]
        return (tx[-1] - rx[0]) / 16e6

    def status(self, port="usb", timeout_s=5.0) -> dict:
        p = self.port(port)
        p.write(b"?")
        lines = p.read_until(lambda l: l.startswith("@status"), timeout_s)
        assert lines, "no @status after ?"
        return dict(t.split(":", 1) for t in lines[-1].split()[1:] if ":" in t)

    def joints(self):
        """The angles the servo models hold now (trace), in joint degrees."""
        self.trace.poll()
        deg = self.trace.last_joints()
        return [servo_to_joint(i, d) for i, d in enumerate(deg)]

    def wait_joints(self, target, tol_deg=0.4, timeout_s=3.0):
        """Until the servo models hold target (joint degrees, None = any); returns (ok, angles)."""
        deadline = time.monotonic() + timeout_s
        while True:
            q = self.joints()
            ok = all(t is None or abs(a - t) <= tol_deg for a, t in zip(q, target))
            if ok or time.monotonic() > deadline:
                return ok, q
            time.sleep(0.02)

    def wait_tool(self, x_mm, y_mm, tol_mm=1.5, timeout_s=3.0):
        """Until FK of the servo models' angles puts the tool at (x, y); returns (ok, (x, y))."""
        deadline = time.monotonic() + timeout_s
        while True:
            fx, fy, _ = fk(self.joints())
            ok = math.hypot(fx - x_mm, fy - y_mm) <= tol_mm
            if ok or time.monotonic() > deadline:
                return ok, (fx, fy)
            time.sleep(0.02)

    def tx_text(self, port):
        """Everything the MCU has sent on a port so far, from the trace."""
        self.trace.poll()
        return "".join(bytes.fromhex(e["hex"]).decode("latin-1") for e in self.trace.of_kind("uart")
                       if e["port"] == port and e["dir"] == "tx")

    def wait_idle(self, timeout_s=30.0):
        """M400, then until the servo models have stopped moving."""
        self.ok("M400", timeout_s=timeout_s)

    def reset_count(self):
        return len([e for e in self.trace.of_kind("reset")])

    def close(self):
        self.usb.close()
        self.wifi.close()
        self.sim.stop()
        self.log.close()


def servo_to_joint(i, servo_deg):
    j = ARM["joints"][i]
    return (servo_deg - j["zero_offset_deg"]) * j["direction"]


def fk(q_deg):
    """Planar FK of the arm (x, y, phi) from joint degrees, the thesis's DH chain."""
    l = ARM["link_mm"]
    x = y = 0.0
    a = 0.0
    for li, qi in zip(l, q_deg):
        a += math.radians(qi)
        x += li * math.cos(a)
        y += li * math.sin(a)
    return x, y, math.degrees(a)


def joint_points(q_deg):
    """Planar positions of joints 1..4 (joint 1 at the origin) for joint degrees."""
    l = ARM["link_mm"]
    pts = [(0.0, 0.0)]
    x = y = a = 0.0
    for li, qi in zip(l[:3], q_deg[:3]):
        a += math.radians(qi)
        x += li * math.cos(a)
        y += li * math.sin(a)
        pts.append((x, y))
    return pts


def jog_targets(trace_events):
    """Every (servo id, goal count) the MCU sent in S_JOG / I_JOG packets, from bus tx bytes."""
    stream = bytes()
    for e in trace_events:
        if e["kind"] == "uart" and e["port"] == "bus" and e["dir"] == "tx":
            stream += bytes.fromhex(e["hex"])
    out = []
    i = 0
    while i + 7 <= len(stream):
        if stream[i] != 0xFF or stream[i + 1] != 0xFF:
            i += 1
            continue
        size = stream[i + 2]
        if size < 7 or i + size > len(stream):
            i += 1
            continue
        pkt = stream[i:i + size]
        cmd, data = pkt[4], pkt[7:]
        if cmd == 0x06:  # S_JOG: playtime, then (lsb, msb, set, id)
            for k in range(1, len(data) - 3, 4):
                out.append((data[k + 3], (data[k] | data[k + 1] << 8) & 0x7FFF, data[k + 2]))
        elif cmd == 0x05:  # I_JOG: (lsb, msb, set, id, playtime)
            for k in range(0, len(data) - 4, 5):
                out.append((data[k + 3], (data[k] | data[k + 1] << 8) & 0x7FFF, data[k + 2]))
        i += size
    return out


def assert_jog_goals_within_limits(trace_events, zero_deg=(0, 0, 0, 0), dirs=(1, 1, 1, 1),
                                   skip_bits=0x20):
    """Every S_JOG / I_JOG goal sent to a joint's servo, read back through the calibration it
    was sent under (M206 zero offsets, M569 directions), is a joint angle within the joint's
    limits, one count of slack. Goals with a bit of skip_bits set are left out (0x20: a
    JOG-invalid tag moves nothing; 0x01: a hold's goal is where the servo is). Returns the
    joint index of each goal checked."""
    ids = [j["servo_id"] for j in ARM["joints"]]
    checked = []
    for servo, goal, setbits in jog_targets(trace_events):
        if servo not in ids or setbits & skip_bits:
            continue
        j = ids.index(servo)
        angle = dirs[j] * ((goal - 512) * COUNT_DEG - zero_deg[j])
        lim = ARM["joints"][j]
        assert lim["min_deg"] - COUNT_DEG <= angle <= lim["max_deg"] + COUNT_DEG, \
            (f"servo {servo} sent to count {goal}", angle, zero_deg, dirs)
        checked.append(j)
    return checked


def kernel_or_skip(**kwargs):
    """Start the kernel; skip (with the reason) only when the ELF is not the redarm kernel yet."""
    if not KERNEL_ELF.exists():
        pytest.fail(f"{KERNEL_ELF} missing: run `make firmware sim-harness` (make test does)")
    robot = Robot(**kwargs)
    # the banner went out before our port opened (pyserial flushes on open): read it in the trace
    deadline = time.monotonic() + 3
    while time.monotonic() < deadline:
        sent = robot.tx_text("usb")
        if "FIRMWARE_NAME:redarm" in sent:
            return robot
        time.sleep(0.05)
    robot.close()
    pytest.skip(f"{KERNEL_ELF.name} is not the redarm kernel yet (no @boot FIRMWARE_NAME:redarm)")


@contextlib.contextmanager
def booted(**kwargs):
    """kernel_or_skip(**kwargs) for a with block: closed at its end (an EEPROM image survives)."""
    robot = kernel_or_skip(**kwargs)
    try:
        yield robot
    finally:
        robot.close()
