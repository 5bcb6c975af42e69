"""The bridge's side of the Mega's UART: non-blocking pyserial on the asyncio loop, reopened when it goes away."""
import asyncio
import collections
import logging
import os
import time

import serial

from .framing import LineAssembler

log = logging.getLogger("redarm.bridge")

REOPEN_S = 1.0
SILENT_S = 3.0
NOISE_BYTES_PER_S = 64


class MegaLink:
    """Owns the serial port. Calls on_line(text), on_state(state, text), on_cut() on the loop.

    Lines are written whole: write_line() refuses (returns False) when the bounded buffer
    cannot take the whole line, and a partial OS write keeps the rest in the buffer, so no
    line reaches the Mega half-written or interleaved with another.
    """

    def __init__(self, port: str, baud: int = 115200, tx_max_bytes: int = 1024,
                 on_line=None, on_state=None, on_cut=None):
        self.port, self.baud, self.tx_max_bytes = port, baud, tx_max_bytes
        self.on_line = on_line or (lambda line: None)
        self.on_state = on_state or (lambda state, text: None)
        self.on_cut = on_cut or (lambda: None)
        self.ser = None
        self.fd = None
        self.tx = collections.deque()  # whole lines and real-time bytes, in write order
        self.head_sent = 0  # bytes of tx[0] the OS has already taken
        self.state = "absent"
        self.state_text = f"{port} not opened yet"
        self.assembler = LineAssembler()
        self.last_rx = 0.0
        self.last_poll = 0.0
        self.noise_window = [time.monotonic(), 0]
        self._task = None
        self._loop = None

    # --- lifecycle
    async def start(self):
        self._loop = asyncio.get_running_loop()
        self._task = asyncio.create_task(self._supervise())

    async def stop(self):
        if self._task:
            self._task.cancel()
            try:
                await self._task
            except asyncio.CancelledError:
                pass
        self._close("bridge stopped")

    def _set_state(self, state: str, text: str):
        if state != self.state:
            self.state, self.state_text = state, text
            log.info("mega link %s: %s", state, text)
            self.on_state(state, text)

    def _open(self):
        try:
            ser = serial.Serial(self.port, self.baud, timeout=0, write_timeout=0)
        except (serial.SerialException, OSError, ValueError) as exc:
            self._set_state("absent", f"cannot open {self.port}: {exc}")
            return
        self.ser, self.fd = ser, ser.fileno()
        os.set_blocking(self.fd, False)
        self.assembler = LineAssembler()
        self.tx.clear()
        self.head_sent = 0
        self.last_rx = time.monotonic()
        self._loop.add_reader(self.fd, self._readable)
        self._set_state("up", f"{self.port} open at {self.baud} baud")

    def _close(self, why: str):
        if self.fd is not None and self._loop is not None:
            self._loop.remove_reader(self.fd)
            self._loop.remove_writer(self.fd)
        if self.ser is not None:
            try:
                self.ser.close()
            except (OSError, serial.SerialException):
                pass
        self.ser = self.fd = None
        self.tx.clear()
        self.head_sent = 0
        self._set_state("absent", why)

    async def _supervise(self):
        while True:
            if self.ser is None:
                self._open()
            elif self.state == "up" and time.monotonic() - self.last_rx > SILENT_S \
                    and self.last_poll > self.last_rx:
                self._set_state("silent", f"nothing from the Mega for {SILENT_S:.0f} s")
            await asyncio.sleep(REOPEN_S if self.ser is None else 0.25)

    # --- reading
    def _readable(self):
        try:
            data = os.read(self.fd, 4096)
        except BlockingIOError:
            return
        except OSError as exc:  # EIO: the pty's other side closed, or USB unplugged
            self._close(f"{self.port} went away: {exc.strerror or exc}")
            return
        if not data:
            self._close(f"{self.port} closed")
            return
        now = time.monotonic()
        self.last_rx = now
        lines, cuts, noise = self.assembler.feed(data)
        if now - self.noise_window[0] > 1.0:
            self.noise_window = [now, 0]
        self.noise_window[1] += noise
        if self.noise_window[1] > NOISE_BYTES_PER_S:
            self._set_state("noisy", f"{self.noise_window[1]} bytes of noise within 1 s: wrong baud rate, a reset or a loose wire?")
        elif self.state in ("silent", "noisy") and lines and noise == 0:
            self._set_state("up", "lines arrive again")
        for _ in range(cuts):
            self.on_cut()
        for line in lines:
            self.on_line(line)

    # --- writing
    @property
    def is_open(self) -> bool:
        return self.ser is not None

    def pending_bytes(self) -> int:
        return sum(len(c) for c in self.tx) - self.head_sent

    def write_line(self, line: str) -> bool:
        data = line.encode("ascii") + b"\n"
        if self.ser is None or self.pending_bytes() + len(data) > self.tx_max_bytes:
            return False
        self.tx.append(data)
        self._flush()
        return True

    def write_realtime(self, byte: str, drop_pending: bool = False) -> bool:
        """A real-time byte ahead of every line still held here, never inside a started line."""
        if self.ser is None:
            return False
        if byte == "?":
            self.last_poll = time.monotonic()
        keep = 1 if self.head_sent else 0  # a line the OS already began stays whole
        if drop_pending:
            while len(self.tx) > keep:  # the kernel clears its queue on '!'; so do we
                self.tx.pop()
        self.tx.insert(keep, byte.encode("ascii"))
        self._flush()
        return True

    def _flush(self):
        while self.ser is not None and self.tx:
            chunk = self.tx[0]
            try:
                n = os.write(self.fd, chunk[self.head_sent:])
            except BlockingIOError:
                n = 0
            except OSError as exc:
                self._close(f"write to {self.port} failed: {exc.strerror or exc}")
                return
            self.head_sent += n
            if self.head_sent < len(chunk):
                self._loop.add_writer(self.fd, self._flush)
                return
            self.tx.popleft()
            self.head_sent = 0
        if self.fd is not None:
            self._loop.remove_writer(self.fd)
