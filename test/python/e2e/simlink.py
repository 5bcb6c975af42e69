"""Helpers for the end-to-end suite: a line-oriented pyserial port on a harness pty."""
import collections
import time

import serial


class Port:
    """One command port of the virtual robot (usb or wifi pty)."""

    def __init__(self, path, name="usb"):
        self.name = name
        self.ser = serial.Serial(path, 115200, timeout=0.02)
        self.buf = b""
        self.unread = collections.deque()
        self.log = []  # every complete line received, in order

    def write(self, data: bytes):
        self.ser.write(data)

    def send(self, line: str):
        self.ser.write(line.encode("latin-1") + b"\n")

    def _fill(self):
        chunk = self.ser.read(4096)
        if chunk:
            self.buf += chunk
        while b"\n" in self.buf:
            raw, self.buf = self.buf.split(b"\n", 1)
            line = raw.rstrip(b"\r").decode("latin-1")
            self.unread.append(line)
            self.log.append(line)
        return bool(chunk)

    def readline(self, timeout_s=10.0):
        """The next unread line, or None on timeout."""
        deadline = time.monotonic() + timeout_s
        while not self.unread and time.monotonic() < deadline:
            self._fill()
        return self.unread.popleft() if self.unread else None

    def read_until(self, predicate, timeout_s=10.0):
        """Unread lines up to and including the first that matches; None if none did in time."""
        deadline = time.monotonic() + timeout_s
        seen = []
        while True:
            while self.unread:
                line = self.unread.popleft()
                seen.append(line)
                if predicate(line):
                    return seen
            if time.monotonic() > deadline:
                return None
            self._fill()

    def drain(self, quiet_s=0.2):
        """Discard input until the port has been quiet for quiet_s."""
        last = time.monotonic()
        while time.monotonic() - last < quiet_s:
            if self._fill():
                last = time.monotonic()
        self.buf = b""
        self.unread.clear()

    def close(self):
        self.ser.close()
