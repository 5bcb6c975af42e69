"""Sending lines with a window: numbered lines, resend from the line the kernel names, credit
from the free slots it reports (`Q:`), per-line timeouts that keepalives reset."""
from collections import deque
from dataclasses import dataclass, field
import queue
import time

from .errors import PortDisconnected, ProtocolViolation, ReplyTimeout, RobotError, RobotHalted
from .framing import Data, Event, Reply, numbered
from .link import KEEPALIVE_KINDS
from .transport import Closed

FALLBACK_WINDOW = 2      # lines in flight when the kernel reports no free slots
MAX_WINDOW = 16
DEFAULT_RX_BYTES = 64    # the Arduino core's receive ring, unless the table says otherwise
QUIET_S = 0.25           # after a resend request: how long silence means the rest was lost
POLL_S = (0.02, 0.2)     # queue full and nothing in flight: `?` from this often, backing off to this
MAX_PROBES = 3           # timeouts on one line before giving up (each re-sends it)
MAX_RESENDS_PER_LINE = 10
BARRIER_FLAGS = {"waits", "sync"}  # the reply comes when the action ends: alone in flight
HALT_EVENTS = {"fault", "error", "stop", "boot"}  # the kernel stopped motion (or reset) on its own
# errors that only a damaged line can cause (the client checked it before sending): send it again
TRANSPORT_ERRORS = {"overflow", "bad_character", "line_too_long"}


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


class Exchange:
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
            finished = sum(self.done)
            if finished == total or (self.stopped and not self.inflight):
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
                    for _ in range(self.stale):  # merged or swallowed lines: no reply will come
                        self.inflight.popleft()
                    self.stale = 0
                elif self.inflight:
                    self._on_timeout()
                    last_progress = time.monotonic()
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
            if live and (self.barrier[idx] or self.barrier[self.inflight[-1].idx]):
                return
            if self.num[idx] is None:
                self.num[idx] = self.link.next_n
                self.link.next_n += 1
            text = numbered(self.num[idx], self.cmds[idx]) if self.link.numbered else self.cmds[idx]
            nbytes = len(text) + 1
            if live and sum(t.nbytes for t in self.inflight) + nbytes > self.rx_bytes:
                return
            self.link.write_line(text)
            self.inflight.append(_Tx(idx, self.epoch, nbytes))
            self.send_ptr += 1
            if self.credit is not None:
                self.credit -= 1

    # -- replies -----------------------------------------------------------------------------
    def _on_reply(self, reply: Reply):
        if not self.inflight:
            self.link._publish(reply)  # a late reply to an earlier exchange: shown, not used
            return
        tx = self.inflight.popleft()
        if self.stale:
            self.stale -= 1
            if not reply.ok and reply.resend is None and not self.done[tx.idx]:
                self._finish(tx.idx, reply)  # it ran and failed: the re-send will be refused
            self.data = []
            return
        if reply.resend is not None and self.link.numbered:
            self.data = []
            self._rewind(reply.resend, drain=True)
            return
        if self.link.numbered and not reply.ok and \
                self.link.table.error_name(reply.code) in TRANSPORT_ERRORS:
            self.data = []
            self._rewind(self.num[tx.idx], drain=True)
            return
        if reply.ok and self.link.numbered and reply.tokens.get("N"):
            tx = self._match_ack(tx, reply)
            if tx is None:
                return
        self._finish(tx.idx, reply)

    def _match_ack(self, tx, reply):
        """`ok N:<last line>` names the line it answers: replies lost on the way back show up
        as a number beyond the front line, a late reply as one before it."""
        try:
            n_ack = int(reply.tokens["N"])
        except ValueError:
            return tx
        while self.num[tx.idx] < n_ack and self.inflight:
            self.done[tx.idx] = True  # the kernel took it; its reply was lost
            self.result.acked += 1
            self.result.lost_replies += 1
            tx = self.inflight.popleft()
        if self.num[tx.idx] > n_ack:
            self.inflight.appendleft(tx)
            self.link._publish(reply)  # a late reply to a line already settled
            return None
        return tx

    def _finish(self, idx, reply):
        reply.data, self.data = self.data, []
        self.done[idx] = True
        self.replies[idx] = reply
        self.link.acked_since_sync += 1
        if reply.ok:
            self.result.acked += 1
            if reply.free_slots is not None:
                self.credit = reply.free_slots - self._live()
            if self.on_ack:
                self.on_ack(idx, reply)
            return
        table = self.link.table
        text = reply.text or table.error_text(reply.code)
        lineno = self.sources[idx] if self.sources else None
        err = RobotError(reply.code, table.error_name(reply.code), text, line=self.cmds[idx],
                         lineno=lineno, source=self.source_name)
        if self.result.error is None:
            self.result.error = err
            self.stopped = True
            if self.halt_on_error:
                self.link.realtime("!")

    def _rewind(self, n, drain):
        idx = self._index_of(n)
        count = self.resends_at.get(n, 0) + 1
        self.resends_at[n] = count
        if count > MAX_RESENDS_PER_LINE:
            raise ProtocolViolation(f"the kernel refused line {n} (`{self.cmds[idx]}`) {count - 1} times; "
                                    "the link is too noisy or the kernel's numbering is off")
        for i in range(len(self.cmds)):
            if i < idx and self.num[i] is not None and not self.done[i]:
                self.done[i] = True  # the kernel has it: its reply was lost on the way back
                self.result.acked += 1
                self.result.lost_replies += 1
            elif i >= idx and self.done[i] and self.replies[i] is None:
                self.done[i] = False
        if self.credit is not None:  # refused lines took no slot
            self.credit += len(self.inflight) + (1 if drain else 0)
        self.send_ptr = idx
        self.epoch += 1
        self.result.resends += 1
        if drain:
            self.stale = len(self.inflight)
        else:
            self.inflight.clear()
            self.stale = 0

    def _index_of(self, n):
        first = self.num[0]
        sent = [v for v in self.num if v is not None]
        if first is not None and first <= n <= sent[-1]:
            return n - first
        if sent and n == sent[-1] + 1:
            return len(sent)  # everything sent has arrived; replies were lost
        if n == self.link.origin_n and self.link.acked_since_sync == 0 and first is not None:
            # the kernel counts from the M110 number itself: follow it
            shift = first - n
            self.num = [None if v is None else v - shift for v in self.num]
            self.link.next_n -= shift
            return 0
        raise ProtocolViolation(f"the kernel asked to resend line {n}, which this exchange never sent "
                                f"(lines {first}..{sent[-1] if sent else first})")

    def _on_timeout(self):
        tx = self.inflight[0]
        if self.link.numbered and self.probes < MAX_PROBES:
            self.probes += 1
            self.result.timeouts += 1
            self._rewind(self.num[tx.idx], drain=False)
            return
        t = self.timeouts_s[tx.idx]
        lineno = self.sources[tx.idx] if self.sources else None
        where = f"{self.source_name}:{lineno}: " if self.source_name and lineno else ""
        tries = f" (sent {self.probes + 1} times)" if self.link.numbered else ""
        raise ReplyTimeout(f"{where}no reply to `{self.cmds[tx.idx]}` within {t:g} s{tries}",
                           line=self.cmds[tx.idx], timeout_s=t)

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
