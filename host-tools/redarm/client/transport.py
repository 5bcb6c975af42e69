"""The byte pipe to the robot over pyserial (device paths, ptys, `socket://host:port`), with a
reader thread that turns the incoming bytes into lines."""
import os
import threading

import serial

from .errors import PortDisconnected, PortError

DEFAULT_BAUD = 115200
_READ_POLL_S = 0.05


class Closed:
    """Put on the line queue when the port is gone; `error` says why (None: closed by us)."""

    def __init__(self, error=None):
        self.error = error


class Transport:
    """An open port. Received lines (str, no line ending) go to `on_line(text)` from the reader
    thread; when the port dies `on_close(Closed)` is called once."""

    def __init__(self, port: str, baud: int = DEFAULT_BAUD, open_timeout_s: float = 2.0):
        self.port = port
        self.bytes_in = 0
        self.bytes_out = 0
        self._write_lock = threading.Lock()
        self._stop = threading.Event()
        self._on_line = lambda text: None
        self._on_close = lambda closed: None
        self._thread = None
        self.closed = None
        try:
            if "://" in port:
                self._ser = serial.serial_for_url(port, baudrate=baud, timeout=_READ_POLL_S,
                                                  write_timeout=open_timeout_s, do_not_open=True)
                if port.startswith("socket://"):
                    self._ser.timeout = _READ_POLL_S
                self._ser.open()
            else:
                if not os.path.exists(port):
                    raise PortError(f"{port}: no such port (is the robot plugged in? "
                                    "try `ls /dev/ttyACM* /dev/ttyUSB*`)")
                # exclusive: a second program on the same port would steal half the replies
                self._ser = serial.Serial(port, baudrate=baud, timeout=_READ_POLL_S,
                                          write_timeout=open_timeout_s, exclusive=True)
        except PortError:
            raise
        except (serial.SerialException, OSError, ValueError) as exc:
            reason = _reason(exc)
            if "exclusively lock" in str(exc) or "temporarily unavailable" in reason:
                reason = "busy: another program has it open (redarm serve? screen? another redarm?)"
            raise PortError(f"{port}: cannot open: {reason}") from None

    def start(self, on_line, on_close):
        self._on_line, self._on_close = on_line, on_close
        self._thread = threading.Thread(target=self._read_loop, name=f"redarm-rx {self.port}", daemon=True)
        self._thread.start()

    def write(self, data: bytes) -> None:
        if self.closed is not None:
            raise PortDisconnected(f"{self.port}: port closed ({self.closed.error or 'by the client'})")
        with self._write_lock:
            try:
                self._ser.write(data)
                self._ser.flush()
            except (serial.SerialException, OSError) as exc:
                raise PortDisconnected(f"{self.port}: write failed: {_reason(exc)}") from None
        self.bytes_out += len(data)

    def close(self) -> None:
        self._stop.set()
        if self._thread and self._thread is not threading.current_thread():
            self._thread.join(timeout=1.0)
        sock = getattr(self._ser, "_socket", None)
        if sock is not None:  # pyserial's socket close sleeps 0.3 s "for quick reconnects": skip that
            try:
                sock.close()
            except OSError:
                pass
            self._ser._socket = None
            self._ser.is_open = False
        try:
            self._ser.close()
        except (serial.SerialException, OSError):
            pass
        if self.closed is None:
            self.closed = Closed(None)

    def _read_loop(self):
        pending = bytearray()
        error = None
        while not self._stop.is_set():
            try:
                chunk = self._ser.read(max(1, self._ser.in_waiting or 0))
            except (serial.SerialException, OSError, TypeError, AttributeError) as exc:
                if not self._stop.is_set():
                    error = _reason(exc)
                break
            if not chunk:
                continue
            self.bytes_in += len(chunk)
            pending += chunk
            while True:
                end = pending.find(b"\n")
                if end < 0:
                    break
                raw = bytes(pending[:end]).rstrip(b"\r")
                del pending[:end + 1]
                self._on_line(raw.decode("ascii", "replace"))
            if len(pending) > 4096:  # a line that long is noise: keep memory bounded
                self._on_line(bytes(pending).decode("ascii", "replace"))
                pending.clear()
        if error is not None or not self._stop.is_set():
            self.closed = Closed(error or "port closed")
            self._on_close(self.closed)


def _reason(exc) -> str:
    text = str(exc) or type(exc).__name__
    # pyserial wraps errno texts as "[Errno 2] could not open port ...: [Errno 2] No such file"
    return text.split("] ")[-1] if "] " in text else text
