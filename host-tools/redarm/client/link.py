"""One session with the kernel: the line queue from the reader thread, events kept apart from
replies, numbering state, the connect handshake, real-time bytes and status requests."""
import queue
import sys
import threading
import time

from .errors import CommandInvalid, NotResponding, PortDisconnected, ReplyTimeout
from .framing import Data, Event, Reply, classify
from .transport import Closed

KEEPALIVE_KINDS = {"busy", "keepalive"}
DEFAULT_TIMEOUT_S = 5.0
DEFAULT_WAIT_TIMEOUT_S = 120.0
_LONG_FLAGS = {"waits", "sync"}  # the reply comes when the action (or the queue) has ended


class Link:
    """Lines to and from one kernel. `listeners` get every event (`Event`) and every line that
    arrives while no command is waiting (`Data`, stray `Reply`), from the reader thread."""

    def __init__(self, transport, table, numbered=True, timeout_s=DEFAULT_TIMEOUT_S,
                 wait_timeout_s=DEFAULT_WAIT_TIMEOUT_S, raw_listeners=None):
        self.transport = transport
        self.table = table
        self.numbered = numbered
        self.timeout_s = timeout_s
        self.wait_timeout_s = wait_timeout_s
        self.next_n = 1
        self.origin_n = 0
        self.acked_since_sync = 0
        self.need_sync = False
        self.listeners = []
        self.raw_listeners = list(raw_listeners or [])  # fn(direction "rx"/"tx", text): a wire log
        self.events = queue.Queue(maxsize=1000)  # unsolicited lines for whoever polls
        self.last_status = None
        self.boot_seen = 0
        self._inbox = queue.Queue()
        self._busy = False
        self._lock = threading.RLock()  # one command exchange at a time
        self._status_cond = threading.Condition()
        self._status_seq = 0
        transport.start(self._on_line, self._on_close)

    # -- reader thread side ------------------------------------------------------------------
    def _on_line(self, text):
        for fn in self.raw_listeners:
            fn("rx", text)
        item = classify(text)
        if isinstance(item, Event):
            if item.kind == "status":
                with self._status_cond:
                    self.last_status = item
                    self._status_seq += 1
                    self._status_cond.notify_all()
            elif item.kind == "boot":
                self.boot_seen += 1
            self._publish(item)
            if self._busy:
                self._inbox.put(item)
            return
        if self._busy:
            self._inbox.put(item)
        else:
            self._publish(item)

    def _on_close(self, closed):
        self._inbox.put(closed)
        with self._status_cond:
            self._status_cond.notify_all()

    def _publish(self, item):
        try:
            self.events.put_nowait(item)
        except queue.Full:  # nobody reads the queue: keep the newest
            try:
                self.events.get_nowait()
                self.events.put_nowait(item)
            except (queue.Empty, queue.Full):
                pass
        for fn in list(self.listeners):
            try:
                fn(item)
            except Exception as exc:  # a user's callback must not kill the reader thread
                print(f"redarm.client: event callback {getattr(fn, '__name__', fn)} raised "
                      f"{type(exc).__name__}: {exc}", file=sys.stderr)

    # -- caller side -------------------------------------------------------------------------
    def write_line(self, text):
        for fn in self.raw_listeners:
            fn("tx", text)
        self.transport.write(text.encode("ascii") + b"\n")

    def realtime(self, byte: str):
        """Send a real-time byte (`!`, `?`): the kernel acts on it before any queued line."""
        for fn in self.raw_listeners:
            fn("tx", byte)
        self.transport.write(byte.encode("ascii"))

    def wait_status(self, timeout_s=None) -> Event:
        """Ask with `?` and return the next `@status` event."""
        timeout_s = self.timeout_s if timeout_s is None else timeout_s
        with self._status_cond:
            seq = self._status_seq
        self.realtime("?")
        deadline = time.monotonic() + timeout_s
        with self._status_cond:
            while self._status_seq == seq:
                if self.transport.closed is not None:
                    raise PortDisconnected(f"{self.transport.port}: port closed")
                left = deadline - time.monotonic()
                if left <= 0:
                    raise ReplyTimeout(f"no @status line within {timeout_s:g} s after `?`",
                                       line="?", timeout_s=timeout_s)
                self._status_cond.wait(left)
            return self.last_status

    def prepare(self, line, lineno=None, source=None):
        """Check a line against the table; None when there is nothing to send."""
        text = self.table.normalise(line, lineno=lineno, source=source)
        if text and self.numbered and text.split()[0] == "M110":
            raise CommandInvalid("the client numbers the lines itself; M110 would break that",
                                 line=text, lineno=lineno, source=source)
        return text

    def timeout_for(self, text) -> float:
        words = text.split()
        code = words[0]
        command = self.table.commands.get(code)
        base = self.timeout_s
        if code == "M400" or (command and _LONG_FLAGS & {str(f).lower() for f in command.flags}):
            base = max(base, self.wait_timeout_s)
        if code == "G4":
            for word in words[1:]:
                if word[0] == "P":
                    base += float(word[1:]) / 1000.0
                elif word[0] == "S":
                    base += float(word[1:])
        return base

    def handshake(self, connect_timeout_s=5.0, attempt_s=0.6, boot_wait_s=0.0):
        """`M110 N0` until the kernel answers: proves it is there and sets the line numbers.
        `boot_wait_s`: first give a board that resets on open (a Mega on USB) that long to say
        `@boot`, so the first lines do not land in its bootloader."""
        deadline = time.monotonic() + connect_timeout_s
        noise = 0
        with self._lock:
            self._drain()
            self._busy = True
            try:
                if boot_wait_s > 0:
                    self._await_boot(min(boot_wait_s, connect_timeout_s))
                refusals = 0
                while True:
                    self.write_line("M110 N0" if self.numbered else "M115")
                    reply, junk = self._await_reply(min(attempt_s, max(0.05, deadline - time.monotonic())))
                    noise += junk
                    if reply is not None:
                        if reply.ok:
                            self.next_n, self.origin_n, self.acked_since_sync = 1, 0, 0
                            self.need_sync = False
                            return reply
                        # a half line left by an earlier session glued to ours: try again, twice
                        refusals += 1
                        if refusals >= 3:
                            return reply  # the caller raises it
                    if time.monotonic() >= deadline:
                        hint = (f"; got {noise} lines that are not protocol replies (wrong baud rate?)"
                                if noise else "")
                        raise NotResponding(f"{self.transport.port}: no answer from a redarm kernel within "
                                            f"{connect_timeout_s:g} s{hint}", line="M110 N0",
                                            timeout_s=connect_timeout_s)
            finally:
                self._busy = False

    def _await_boot(self, timeout_s):
        end = time.monotonic() + timeout_s
        while (left := end - time.monotonic()) > 0:
            try:
                item = self._inbox.get(timeout=left)
            except queue.Empty:
                return
            if isinstance(item, Closed):
                self._inbox.put(item)
                return
            if isinstance(item, Event) and item.kind == "boot":
                return

    def _await_reply(self, timeout_s):
        """The next final reply within timeout_s (None if none) and how many other lines came."""
        end = time.monotonic() + timeout_s
        junk = 0
        while True:
            left = end - time.monotonic()
            if left <= 0:
                return None, junk
            try:
                item = self._inbox.get(timeout=left)
            except queue.Empty:
                return None, junk
            if isinstance(item, Closed):
                raise PortDisconnected(f"{self.transport.port}: port closed ({item.error})")
            if isinstance(item, Reply):
                return item, junk
            if isinstance(item, Data):
                junk += 1
            elif isinstance(item, Event) and item.kind == "boot":
                return None, junk  # it just (re)started: what we sent before is lost

    def _drain(self):
        while True:
            try:
                item = self._inbox.get_nowait()
            except queue.Empty:
                return
            if isinstance(item, Closed):
                self._inbox.put(item)
                return
            if not isinstance(item, Event):
                self._publish(item)

    def close(self):
        self.transport.close()
