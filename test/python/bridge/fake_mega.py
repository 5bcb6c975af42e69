"""A fake Mega on a pty pair, for the bridge and browser tests: replies, status, motion, silence, babble."""
import math
import os
import re
import threading
import time
import tty

import numpy as np

from redarm.kinematics import TYPE_NAMES, classify, fk

WORD = re.compile(r"([A-Z])(-?[0-9.]+)")


class FakeMega:
    """mode: 'normal', 'silent' (never answers), 'babble' (noise bytes, no newlines)."""

    def __init__(self, mode: str = "normal", speed_deg_s: float = 120.0):
        self.master, self.slave = os.openpty()
        tty.setraw(self.slave)
        self.path = os.ttyname(self.slave)
        self.mode = mode
        self.speed = speed_deg_s
        self.joints = [0.0, 0.0, 0.0, 0.0]
        self.target = list(self.joints)
        self.motors = False
        self.state = "idle"
        self.z_mm, self.grip = 30.0, 100.0
        self.sequences = {}
        self.received = []  # every line, as the Mega saw it
        self.realtime = []  # real-time bytes in arrival order
        self.raw = bytearray()
        self.lock = threading.Lock()
        self.stop_flag = False
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def close(self):
        self.stop_flag = True
        self.thread.join(2)
        for fd in (self.master, self.slave):
            try:
                os.close(fd)
            except OSError:
                pass

    def send(self, line: str):
        os.write(self.master, line.encode() + b"\r\n")

    def status_line(self) -> str:
        q = np.radians(self.joints)
        x, y, _z, phi = fk(q)
        return (f"@status state:{self.state} X:{x:.2f} Y:{y:.2f} Z:{self.z_mm:.2f} R:{math.degrees(phi):.2f} "
                + " ".join(f"{w}:{v:.2f}" for w, v in zip("ABCD", self.joints))
                + f" G:{self.grip:.0f} type:{TYPE_NAMES[int(classify(q))]} Q:8 V:7.4 T:31")

    def _run(self):
        buf = bytearray()
        last = time.monotonic()
        os.set_blocking(self.master, False)
        while not self.stop_flag:
            try:
                data = os.read(self.master, 4096)
            except BlockingIOError:
                data = b""
            except OSError:
                return
            now = time.monotonic()
            self._step(now - last)
            last = now
            if self.mode == "babble":
                os.write(self.master, bytes(range(128, 256))[:64])
            for b in data:
                self.raw.append(b)
                if self.mode == "silent":
                    continue
                ch = chr(b)
                if ch in "!?":
                    self.realtime.append(ch)
                    if ch == "!":
                        self.target = list(self.joints)
                        self.state = "stopped"
                        self.send("@stop reason:realtime")
                    else:
                        self.send(self.status_line())
                    continue
                if ch == "\n":
                    line = buf.decode("ascii", "replace").rstrip("\r")
                    buf.clear()
                    with self.lock:
                        self.received.append(line)
                    self._line(line)
                else:
                    buf.append(b)
            if not data:
                time.sleep(0.005)

    def _step(self, dt: float):
        moving = False
        for i in range(4):
            d = self.target[i] - self.joints[i]
            if abs(d) > 1e-6:
                moving = True
                self.joints[i] += max(-self.speed * dt, min(self.speed * dt, d))
        if self.state in ("idle", "holding", "moving"):
            self.state = "moving" if moving else ("holding" if self.motors else "idle")

    def _line(self, line: str):
        """The subset of docs/protocol.md the UI uses, with the kernel's states and error codes."""
        words = dict(WORD.findall(line.upper()))
        cmd = line.split()[0].upper() if line.split() else ""
        stopped = self.state in ("stopped", "fault")
        if stopped and cmd not in ("M999", "M18", "M114", "M115", "M122", "M2411", "M2413"):
            self.send("error:16 stopped: send M999 first")
            return
        if cmd == "M115":
            self.send("FIRMWARE_NAME:redarm-fake PROTOCOL_VERSION:1")
        elif cmd == "M17":
            self.motors = True
            self.state = "holding"
        elif cmd == "M18":
            self.motors = False
            if not stopped:
                self.state = "idle"
        elif cmd == "M999":
            self.state = "holding" if self.motors else "idle"
        elif cmd == "M114":
            self.send(self.status_line()[len("@status "):].split(" ", 1)[1])
        elif cmd == "M122":
            for i, v in enumerate(self.joints):
                self.send(f"servo joint:{i + 1} seen:1 status:0x00 detail:0x40 torque:0x60 volt:7.40 "
                          f"temp_raw:{96 + i} count:512 fault:ok")  # the kernel's M122 format
            self.send("bus ready:1 requests:48 replies:48 timeouts:0 retries:0 bad_checksums:0 jogs:2")
        elif cmd in ("G0", "G1", "G28"):
            if not self.motors:
                self.send("error:18 motors are off: send M17")
                return
            if cmd == "G28":
                self.target = [0.0] * 4
            for i, w in enumerate("ABCD"):
                if w in words:
                    v = float(words[w])
                    if not -90 <= v <= 90:
                        self.send(f"error:13 {w}{v} outside the joint limits")
                        return
                    self.target[i] = v
            if "Z" in words:
                self.z_mm = float(words["Z"])
            self.state = "moving"
        elif cmd == "M280":
            if words.get("P") == "0":
                self.z_mm = float(words.get("S", self.z_mm))
            else:
                self.grip = float(words.get("S", self.grip))
        elif cmd == "M2410":
            self.sequences.setdefault(int(words.get("S", 0)), []).append(
                (list(self.target), self.z_mm, self.grip))
        elif cmd == "M2411":
            for q, z, g in self.sequences.get(int(words.get("S", 0)), []):
                self.send(" ".join(f"{w}:{v:.2f}" for w, v in zip("ABCD", q)) + f" Z:{z:.1f} G:{g:.0f}")
        elif cmd == "M2412":
            pts = self.sequences.get(int(words.get("S", 0)), [])
            if pts:
                self.target = list(pts[-1][0])
                self.state = "moving"
        elif cmd == "M2413":
            self.sequences.pop(int(words.get("S", 0)), None)
        elif cmd not in ("G4", "M400", "M503", "M154"):
            self.send(f"error:1 unknown command {cmd}")
            return
        self.send("ok Q:8")
