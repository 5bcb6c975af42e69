"""A fake redarm kernel for the client tests: speaks the TEAM.md grammar over a socket or a pty,
with numbered lines, checksums, a move queue with free slots, events, and injectable faults."""
import os
from pathlib import Path
import queue
import re
import select
import socket
import threading
import time
import tty

FIXTURE_TABLE = Path(__file__).resolve().parent / "protocol_fixture.json"
MOVES = [f"G0 X{100 + i} Y{i % 7}" for i in range(120)]  # a stream the tests send
_NUM_RE = re.compile(r"^N(\d+) ([^*]*)\*(\d+)$")


def xor(text):
    v = 0
    for b in text.encode():
        v ^= b
    return v


class FakeRobot:
    """Knobs (set before or while a client talks): corrupt_in / drop_in / merge_in (indices of
    received lines to corrupt, lose, or glue to the next), drop_reply (indices of replies lost on
    the way out), reply_delay_s, report_q (Q: in each ok), silent, fail (code -> (err, text)),
    queue_slots, move_s, busy_every_s (keepalive during M400/G4), chatter (an @status event
    before every reply). `executed` lists the commands run, in order (M115 left out)."""

    def __init__(self, queue_slots=4, move_s=0.0, report_q=True):
        # report_q: the kernel supports M2304 (Q: and N: in every ok once it is on)
        self.queue_slots = queue_slots
        self.move_s = move_s
        self.report_q = report_q
        self.corrupt_in, self.drop_in, self.merge_in, self.drop_reply = set(), set(), set(), set()
        self.reply_delay_s = 0.0
        self.silent = False
        self.fail = {}
        self.busy_every_s = None
        self.chatter = False
        self.data_before_ok = []
        self.m110_next_is_n = False   # a kernel that counts from the M110 number itself
        self.reply_m115 = "FIRMWARE_NAME:redarm FIRMWARE_VERSION:0.1 PROTOCOL_VERSION:1"
        self.m110_ignored = False     # answers M110 ok but keeps its count (a lost or odd M110)
        self.bogus_resend = None      # answer the next numbered line with resend:<this>
        self.blocked = 0              # G0/G1 that came with the queue full (flow control failed)
        self.executed = []
        self.transcript = []  # ("line", text, None) / ("reply", text, dropped), in order
        self.received = []
        self.state = "idle"
        self.pose = {"X": 200.0, "Y": 0.0, "Z": 30.0, "R": 0.0, "A": 0.0, "B": 0.0, "C": 0.0, "D": 0.0}
        self.expected_n = None
        self.advanced_ok = False
        self.check_mode = False
        self.checked = []             # moves seen in check mode (validated, not run)
        self._moves = []  # completion times of queued moves
        self._lines = queue.Queue()
        self._wlock = threading.Lock()
        self._stop = threading.Event()
        self._rx_count = 0
        self._reply_count = 0
        self._glue = ""
        self._out = None
        self._threads = []

    # -- endpoints ---------------------------------------------------------------------------
    def serve_socket(self):
        self._srv = socket.socket()
        self._srv.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self._srv.bind(("127.0.0.1", 0))
        self._srv.listen(1)
        self._start(self._accept_loop)
        return f"socket://127.0.0.1:{self._srv.getsockname()[1]}"

    def serve_pty(self):
        master, slave = os.openpty()
        tty.setraw(slave)
        self._master, self._slave = master, slave
        self._out = lambda data: os.write(master, data)
        self._start(self._pty_loop)
        return os.ttyname(slave)

    def close(self):
        self._stop.set()
        self._lines.put(None)
        for name in ("_conn", "_srv"):
            sock = getattr(self, name, None)
            if sock:
                try:
                    sock.shutdown(socket.SHUT_RDWR)
                except OSError:
                    pass
                sock.close()
        for t in self._threads:
            t.join(timeout=2)
        for fd in (getattr(self, "_master", None), getattr(self, "_slave", None)):
            if fd is not None:
                try:
                    os.close(fd)
                except OSError:
                    pass

    def drop_connection(self):
        """The cable is pulled: the socket closes under the client."""
        conn = getattr(self, "_conn", None)
        if conn:
            conn.shutdown(socket.SHUT_RDWR)
            conn.close()

    def _start(self, target):
        for fn in (target, self._exec_loop):
            t = threading.Thread(target=fn, daemon=True)
            t.start()
            self._threads.append(t)

    def _accept_loop(self):
        while not self._stop.is_set():
            try:
                self._srv.settimeout(0.1)
                conn, _ = self._srv.accept()
            except (socket.timeout, OSError):
                continue
            self._conn = conn
            self._out = conn.sendall
            conn.settimeout(0.05)
            while not self._stop.is_set():
                try:
                    data = conn.recv(4096)
                except socket.timeout:
                    continue
                except OSError:
                    break
                if not data:
                    break
                self._feed(data)
            self._out = None

    def _pty_loop(self):
        while not self._stop.is_set():
            r, _, _ = select.select([self._master], [], [], 0.05)
            if r:
                try:
                    data = os.read(self._master, 4096)
                except OSError:
                    return
                self._feed(data)

    # -- receive side: real-time bytes first, then line assembly ----------------------------
    def _feed(self, data):
        text = data.decode("ascii", "replace")
        for ch in text:
            if ch == "!":
                self._moves.clear()
                self.state = "stopped"
                self.emit("@stop reason:realtime")
            elif ch == "?":
                self.emit(self.status_line())
            elif ch == "\n":
                line, self._glue = self._glue.rstrip("\r"), ""
                idx = self._rx_count
                self._rx_count += 1
                if idx in self.merge_in:
                    self._glue = line  # the newline was lost: the next line sticks to this one
                    continue
                if idx in self.drop_in:
                    self.transcript.append(("dropped", line, None))
                    continue
                if idx in self.corrupt_in and line:
                    mid = len(line) // 2
                    line = line[:mid] + chr(ord(line[mid]) ^ 0x01) + line[mid + 1:]
                self._lines.put(line)
            else:
                self._glue += ch

    def emit(self, line):
        with self._wlock:
            if self._out:
                try:
                    self._out((line + "\n").encode())
                except OSError:
                    pass

    def reply(self, line):
        idx = self._reply_count
        self._reply_count += 1
        if self.reply_delay_s:
            time.sleep(self.reply_delay_s)
        if self.chatter:
            self.emit(self.status_line())
        self.transcript.append(("reply", line, idx in self.drop_reply))
        if idx not in self.drop_reply:
            self.emit(line)

    def status_line(self):
        self._retire()
        p = self.pose
        state = self.state if self.state in ("stopped", "fault") else ("moving" if self._moves else "idle")
        return (f"@status state:{state} X:{p['X']:.2f} Y:{p['Y']:.2f} Z:{p['Z']:.2f} R:{p['R']:.2f} "
                f"A:{p['A']:.2f} B:{p['B']:.2f} C:{p['C']:.2f} D:{p['D']:.2f} G:50 type:RR "
                f"Q:{self.free()} extra:1")

    def free(self):
        self._retire()
        return self.queue_slots - len(self._moves)

    def _retire(self):
        now = time.monotonic()
        while self._moves and self._moves[0] <= now:
            self._moves.pop(0)

    # -- execution ---------------------------------------------------------------------------
    def _exec_loop(self):
        while True:
            line = self._lines.get()
            if line is None:
                return
            self.received.append(line)
            self.transcript.append(("line", line, None))
            if self.silent:
                continue
            self._handle(line)

    def ok(self, extra=""):
        q = f" Q:{self.free()} N:{(self.expected_n or 1) - 1}" if self.advanced_ok else ""
        self.reply(f"ok{q}{extra}")

    def _handle(self, line):
        m = _NUM_RE.match(line)
        if line.startswith("N"):
            if not m or xor(line[:line.rindex("*")]) != int(m.group(3)):
                return self.reply(f"error:5 resend:{self.expected_n} checksum mismatch")
            n, cmd = int(m.group(1)), m.group(2)
            if self.bogus_resend is not None:
                bogus, self.bogus_resend = self.bogus_resend, None
                return self.reply(f"error:6 resend:{bogus} line number out of sequence")
            if n != self.expected_n:
                return self.reply(f"error:6 resend:{self.expected_n} line number out of sequence")
            self.expected_n = n + 1
        else:
            cmd = line
        words = cmd.split()
        if not words:
            return self.ok()
        code = words[0]
        if code == "M110":
            base = int(words[1][1:]) if len(words) > 1 else 0
            if self.m110_ignored:
                return self.ok()
            self.expected_n = base if self.m110_next_is_n else base + 1
            return self.ok()
        if code == "M2304":
            if not self.report_q:
                return self.reply("error:1 unknown command")
            self.advanced_ok = words[1:] == ["S1"]
            return self.ok()
        if code == "M2303":
            self.check_mode = words[1:] == ["S1"]
            return self.ok()
        if code in self.fail:
            err, text = self.fail[code]
            return self.reply(f"error:{err} {text}")
        if self.state == "stopped" and code not in ("M999", "M114", "M115"):
            return self.reply("error:16 stopped: send M999")
        if self.check_mode and code in ("G0", "G1", "G4", "M280"):
            self.checked.append(cmd)
            return self.ok()
        if code != "M115":  # every connect asks it: kept out so tests read what they sent
            self.executed.append(cmd)
        if code in ("G0", "G1"):
            if self.free() <= 0:
                self.blocked += 1
            while self.free() <= 0:  # the kernel holds the ok until a slot frees
                time.sleep(0.002)
            start = self._moves[-1] if self._moves else time.monotonic()
            self._moves.append(max(start, time.monotonic()) + self.move_s)
            try:
                values = {w[0]: float(w[1:]) for w in words[1:] if w[0] != "T"}
            except (ValueError, IndexError):
                self.executed.pop()
                return self.reply("error:10 bad value")
            self.pose.update({k: v for k, v in values.items() if k in self.pose})
            return self.ok()
        if code in ("M400", "G4"):
            end = time.monotonic() + (float(words[1][1:]) / 1000 if code == "G4" else 0)
            last = time.monotonic()
            while (self._moves and code == "M400") or time.monotonic() < end:
                if self.busy_every_s and time.monotonic() - last >= self.busy_every_s:
                    self.emit("@busy")
                    last = time.monotonic()
                time.sleep(0.002)
                self._retire()
            return self.ok()
        if code == "M2301":
            x = float(words[1][1:])
            if x > 400:
                return self.reply("error:12 target unreachable")
            return self.ok(" reach:1 types:RR,LR A:10.00 B:20.00 C:-30.00 D:0.00 type:RR")
        if code == "M114":
            p = self.pose
            self.reply(" ".join(f"{k}:{p[k]:.2f}" for k in "XYZRABCD") + " G:50 type:RR "
                       + " ".join(f"M{k}:{p[k] + 0.1:.2f}" for k in "ABCD"))
            return self.ok()
        if code == "M115":
            self.reply(self.reply_m115)
            return self.ok()
        if code == "M999":
            self.state = "idle"
        for data in self.data_before_ok:
            self.reply(data)
        return self.ok()
