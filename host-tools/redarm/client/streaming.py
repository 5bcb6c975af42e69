"""Sending lines with a window: numbered lines, resend from the line the kernel names, credit
from the free slots it reports (`Q:`), per-line timeouts that keepalives reset."""
from collections import deque
from dataclasses import dataclass, field
import queue
import time

from .acks import Acks
from .errors import PortDisconnected, ReplyTimeout, RobotHalted
from .framing import Data, Event, numbered
from .link import KEEPALIVE_KINDS
from .transport import Closed

FALLBACK_WINDOW = 2      # lines in flight when the kernel reports no free slots
MAX_WINDOW = 16
DEFAULT_RX_BYTES = 192   # three quarters of the kernel's 256-byte receive ring, unless the table says otherwise
QUIET_S = 0.25           # after a resend request: how long silence means the rest was lost
POLL_S = (0.02, 0.2)     # queue full and nothing in flight: `?` from this often, backing off to this
BARRIER_FLAGS = {"waits", "sync"}  # the reply comes when the action ends: alone in flight
HALT_EVENTS = {"fault", "error", "stop", "boot"}  # the kernel stopped motion (or reset) on its own


@dataclass
class StreamResult:
    lines: int = 0
    acked: int = 0
    resends: int = 0
    timeouts: int = 0
    lost_replies: int = 0
    elapsed_s: float = 0.0
    error: object = None
    replies: list = field(default_factory=list)


class _Tx:
    __slots__ = ("idx", "epoch", "nbytes")

    def __init__(self, idx, epoch, nbytes):
        self.idx, self.epoch, self.nbytes = idx, epoch, nbytes


class Exchange(Acks):
    """One run of lines through a link. `on_ack(index, reply)` is called per acknowledged line;
    `sources[i]` (file line numbers) make errors point at the user's file."""

    def __init__(self, link, commands, sources=None, source_name=None, window=None,
                 on_ack=None, halt_on_error=False, keep_replies=True, quiet_s=QUIET_S,
                 halt_events=False):
        self.link = link
        self.cmds = list(commands)
        self.sources = sources
        self.source_name = source_name
        self.max_window = window or MAX_WINDOW
        self.fallback_window = min(FALLBACK_WINDOW, self.max_window)
        self.rx_bytes = int(link.table.rx_buffer or DEFAULT_RX_BYTES)
        self.on_ack = on_ack
        self.halt_on_error = halt_on_error
        self.halt_events = halt_events  # streams stop on @fault/@error/@stop/@boot
        self.keep_replies = keep_replies
        self.quiet_s = quiet_s
        self.timeouts_s = [link.timeout_for(c) for c in self.cmds]
        self.barrier = [_is_barrier(link.table, c) for c in self.cmds]
        self.result = StreamResult(lines=len(self.cmds))
        n = len(self.cmds)
        self.num = [None] * n
        self.done = [False] * n
        self.replies = [None] * n
        self.send_ptr = 0
        self.low = 0          # the first line not done
        self.n_done = 0
        self.n_numbered = 0   # lines numbered so far (always a prefix: numbers go out in order)
        self.inflight = deque()
        self.epoch = 0
        self.stale = 0
        self.credit = None
        self.stopped = False
        self.data = []
        self.probes = 0
        self.resends_at = {}

    # -- main loop ---------------------------------------------------------------------------
    def run(self) -> StreamResult:
        link = self.link
        start = time.monotonic()
        with link._lock:
            link._drain()
            link._busy = True
            try:
                if link.need_sync and link.numbered:
                    self._resync()
                self._loop()
            except BaseException:
                link.need_sync = True  # lines may be in flight: renumber before the next exchange
                raise
            finally:
                link._busy = False
                self.result.elapsed_s = time.monotonic() - start
        if self.keep_replies:
            self.result.replies = self.replies
        if self.result.error is not None:
            raise self.result.error
        return self.result

    def _loop(self):
        last_progress = quiet_until = time.monotonic()
        last_poll = 0.0
        poll_s = POLL_S[0]
        total = len(self.cmds)
        while True:
            self._fill()
            if self.n_done == total or (self.stopped and not self.inflight):
                return
            now = time.monotonic()
            poll = False
            if self.stale:
                deadline = quiet_until
            elif self.inflight:
                deadline = last_progress + self.timeouts_s[self.inflight[0].idx]
            else:  # nothing in flight and no credit: ask for the free slots
                poll = True
                if now - last_poll >= poll_s:
                    self.link.realtime("?")
                    last_poll = now
                    poll_s = min(POLL_S[1], poll_s * 1.5)
                deadline = min(last_poll + poll_s, last_progress + self.link.timeout_s)
            try:
                item = self.link._inbox.get(timeout=max(0.0, deadline - time.monotonic()))
            except queue.Empty:
                now = time.monotonic()
                if self.stale:
                    self._end_drain()  # lines lost or glued together: no reply will come
                elif self.inflight:
                    self._on_timeout()
                    last_progress = time.monotonic()
                    quiet_until = last_progress + self.quiet_s
                elif poll and now - last_progress >= self.link.timeout_s:
                    raise ReplyTimeout(f"the kernel reports a full queue and no @status came for "
                                       f"{self.link.timeout_s:g} s", line="?", timeout_s=self.link.timeout_s)
                continue
            quiet_until = time.monotonic() + self.quiet_s
            if isinstance(item, Closed):
                raise PortDisconnected(f"{self.link.transport.port}: port closed ({item.error})")
            if isinstance(item, Event):
                if self.halt_events and item.kind in HALT_EVENTS:
                    self._on_halt(item)
                if item.kind in KEEPALIVE_KINDS:
                    last_progress = time.monotonic()
                if item.kind == "status" and item.free_slots is not None:
                    self.credit = item.free_slots - self._live()
                    if poll:
                        last_progress = time.monotonic()
                continue
            if isinstance(item, Data):
                self.data.append(item.raw)
                continue
            last_progress = time.monotonic()
            self.probes = 0
            poll_s = POLL_S[0]
            self._on_reply(item)

    def _on_halt(self, event):
        """Stop sending: what is in flight is answered (refused, mostly) and then we raise."""
        if event.kind == "boot":
            self.inflight.clear()  # a reset kernel answers nothing it had
            self.stale = 0
        if self.result.error is None:
            idx = self.inflight[0].idx if self.inflight else max(0, self.send_ptr - 1)
            lineno = self.sources[idx] if self.sources and self.cmds else None
            self.result.error = RobotHalted(event, line=self.cmds[idx] if self.cmds else None,
                                            lineno=lineno, source=self.source_name)
        self.stopped = True

    def _live(self):
        return len(self.inflight) - self.stale

    def _fill(self):
        while not self.stopped and not self.stale and self.send_ptr < len(self.cmds):
            live = self._live()
            if self.credit is None:
                if live >= self.fallback_window:
                    return
            elif self.credit <= 0:
                return
            if live >= self.max_window:
                return
            idx = self.send_ptr
            if self.done[idx]:  # acknowledged while its neighbours were being sent again
                self.send_ptr += 1
                continue
            if live and (self.barrier[idx] or self.barrier[self.inflight[-1].idx]):
                return
            if self.num[idx] is None:
                self.num[idx] = self.link.next_n
                self.link.next_n += 1
                self.n_numbered = idx + 1
            text = numbered(self.num[idx], self.cmds[idx]) if self.link.numbered else self.cmds[idx]
            nbytes = len(text) + 1
            if live and sum(t.nbytes for t in self.inflight) + nbytes > self.rx_bytes:
                return
            self.link.write_line(text)
            self.inflight.append(_Tx(idx, self.epoch, nbytes))
            self.send_ptr += 1
            if self.credit is not None:
                self.credit -= 1

    def _resync(self):
        """After a failed exchange: tell the kernel where numbering stands, unnumbered."""
        n = self.link.next_n - 1
        self.link.write_line(f"M110 N{n}")
        reply, _ = self.link._await_reply(self.link.timeout_s)
        if reply is None:
            raise ReplyTimeout(f"no reply to `M110 N{n}` within {self.link.timeout_s:g} s",
                               line=f"M110 N{n}", timeout_s=self.link.timeout_s)
        self.link.origin_n, self.link.acked_since_sync, self.link.need_sync = n, 0, False


def _is_barrier(table, text):
    command = table.commands.get(text.split()[0])
    return bool(command and BARRIER_FLAGS & {str(f).lower() for f in command.flags})
