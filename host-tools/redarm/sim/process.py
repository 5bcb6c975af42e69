"""Start and stop build/sim/redarm-sim; its first stdout line says where the ptys and trace are."""
import json
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

from ..errors import RedarmError
from ..paths import ARM_JSON, BUILD_DIR, FIRMWARE_ELF

HARNESS = BUILD_DIR / "sim" / "redarm-sim"


def harness_missing(elf: Path = FIRMWARE_ELF) -> str | None:
    """What to build first, as a sentence, or None when everything is there."""
    if not HARNESS.exists():
        return f"the simulator harness {HARNESS} is missing: run `make sim-harness`"
    if not Path(elf).exists():
        return f"the firmware {elf} is missing: run `make firmware`"
    return None


def _copy_lines(src, sink):
    for line in src:
        try:
            sink.write(line)
            sink.flush()
        except (ValueError, OSError):  # the sink was closed: keep draining the pipe
            pass


class SimProcess:
    """One running harness. Use as a context manager, or call stop()."""

    def __init__(self, elf=FIRMWARE_ELF, fast=False, trace=None, gdb_port=0, inject=(),
                 script=None, servo_ids=None, eeprom=None, extra_args=(), stderr=None,
                 start_timeout_s=10.0):
        missing = harness_missing(Path(elf))
        if missing:
            raise RedarmError(missing)
        self.workdir = Path(tempfile.mkdtemp(prefix="redarm-sim-"))
        self.trace_path = Path(trace) if trace else self.workdir / "trace.jsonl"
        self.control_path = self.workdir / "control.sock"
        cmd = [str(HARNESS), "--trace", str(self.trace_path), "--control", str(self.control_path),
               "--arm", str(ARM_JSON)]
        if fast:
            cmd.append("--fast")
        if gdb_port:
            cmd += ["--gdb", str(gdb_port)]
        for item in inject:
            cmd += ["--inject", item]
        if script:
            cmd += ["--script", str(script)]
        if servo_ids:
            cmd += ["--servo-ids", servo_ids]
        if eeprom:
            cmd += ["--eeprom", str(eeprom)]
        cmd += list(extra_args) + [str(elf)]
        self.proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        line = self._first_line(start_timeout_s)
        try:
            self.info = json.loads(line)
        except json.JSONDecodeError as exc:
            try:
                self.proc.wait(5)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
            why = (self.proc.stderr.read() or line or "no output").strip().splitlines()
            self.stop()
            message = why[-1].removeprefix("redarm-sim: ") if why else "no output"
            raise RedarmError(f"the simulator did not start: {message}") from exc
        # the harness's reports (resets, crashes, faults) go on to our stderr or the given file
        sink = stderr if stderr is not None else sys.stderr
        threading.Thread(target=_copy_lines, args=(self.proc.stderr, sink), daemon=True).start()
        self.usb = self.info["usb"]
        self.wifi = self.info["wifi"]
        self._control = None

    def _first_line(self, timeout_s):
        import selectors
        sel = selectors.DefaultSelector()
        sel.register(self.proc.stdout, selectors.EVENT_READ)
        if not sel.select(timeout_s):
            self.stop()
            raise RedarmError(f"the simulator printed nothing within {timeout_s} s")
        return self.proc.stdout.readline()

    def control(self, command: str, timeout_s=5.0) -> dict:
        """Send one harness command (servo 2 silent, reset, stats, ...); returns its JSON reply."""
        if self._control is None:
            self._control = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            self._control.settimeout(timeout_s)
            self._control.connect(str(self.control_path))
            self._control_buf = b""
        self._control.sendall(command.encode() + b"\n")
        while b"\n" not in self._control_buf:
            chunk = self._control.recv(4096)
            if not chunk:
                raise RedarmError("the simulator closed its control socket")
            self._control_buf += chunk
        line, self._control_buf = self._control_buf.split(b"\n", 1)
        reply = json.loads(line)
        if not reply.get("ok"):
            raise RedarmError(f"simulator: {reply.get('msg', line.decode())}")
        return reply

    def alive(self) -> bool:
        return self.proc.poll() is None

    def stop(self, timeout_s=5.0) -> int:
        if self._control_sock_open():
            self._control.close()
            self._control = None
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout_s)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        shutil.rmtree(self.workdir, ignore_errors=True)
        return self.proc.returncode

    def _control_sock_open(self):
        return getattr(self, "_control", None) is not None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.stop()

    def wait_exit(self, timeout_s):
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline and self.proc.poll() is None:
            time.sleep(0.05)
        return self.proc.poll()

