"""Acknowledgement bookkeeping for an exchange: which line each reply answers, and recovery
after resend requests, lost lines or replies, and timeouts."""
from .errors import ProtocolViolation, ReplyTimeout, RobotError
from .framing import Reply

MAX_PROBES = 3           # timeouts on one line before giving up (each drains, then re-sends)
MAX_RESENDS_PER_LINE = 10
# errors that only a damaged line can cause (the client checked it before sending): send it again
TRANSPORT_ERRORS = {"overflow", "bad_character", "line_too_long"}


class Acks:
    """State shared with streaming.Exchange: cmds, num (line numbers), done, replies, inflight
    (transmissions, oldest first), stale (how many of them are being drained), send_ptr."""

    # -- replies -----------------------------------------------------------------------------
    # Every line gets exactly one reply, in order, so replies are matched to transmissions
    # first in, first out. When that order can no longer be trusted (a resend request, a
    # timeout) the lines in flight become "stale": nothing new is sent until each has been
    # answered or the link has been quiet for quiet_s (lines lost or glued together get no
    # reply); then sending resumes from the first line not yet acknowledged. `ok N:<n>` (M2304)
    # names its line, so acknowledgements stay exact even then.
    def _on_reply(self, reply: Reply):
        if not self.inflight:
            self.link._publish(reply)  # a late reply to an earlier exchange: shown, not used
            return
        tx = self.inflight.popleft()
        if self.stale:
            self.stale -= 1
            self._on_stale_reply(tx, reply)
            if not self.stale:
                self._end_drain()
            return
        if reply.resend is not None and self.link.numbered:
            self.data = []
            self._rewind(reply.resend)
            return
        if self.link.numbered and not reply.ok and \
                self.link.table.error_name(reply.code) in TRANSPORT_ERRORS:
            self.data = []
            self._rewind(self.num[tx.idx])
            return
        if reply.ok and self.link.numbered and reply.tokens.get("N"):
            tx = self._match_ack(tx, reply)
            if tx is None:
                return
        self._finish(tx.idx, reply)

    def _on_stale_reply(self, tx, reply):
        self.data, data = [], self.data
        if reply.resend is not None:
            self._accepted_below(reply.resend)
            return
        if reply.ok:
            n_ack = _int(reply.tokens.get("N")) if self.link.numbered else None
            idx = self._index_or_none(n_ack) if n_ack is not None else tx.idx
            if idx is not None and not self.done[idx]:
                reply.data = data
                if self.num[idx] is not None:
                    self._accepted_below(self.num[idx])
                self._finish(idx, reply)
            return
        if self.link.table.error_name(reply.code) not in TRANSPORT_ERRORS and not self.done[tx.idx]:
            reply.data = data
            self._finish(tx.idx, reply)  # it ran and failed: that stands

    def _end_drain(self):
        self.inflight.clear()
        self.stale = 0
        self._advance_low()
        self.send_ptr = min(self.send_ptr, self.low)

    def _advance_low(self):
        """`low`: the first line not yet done (lines before it never need sending again)."""
        while self.low < len(self.cmds) and self.done[self.low]:
            self.low += 1

    def _lost_reply(self, i):
        """The kernel took line i (a later answer says so) but its reply never came."""
        if not self.done[i]:
            self.done[i] = True
            self.n_done += 1
            self.result.acked += 1
            self.result.lost_replies += 1
            if self.on_ack:
                self.on_ack(i, None)

    def _accepted_below(self, n):
        """The kernel has every line numbered below n: those whose reply was lost are done."""
        if self.num[0] is None:
            return
        for i in range(self.low, min(n - self.num[0], self.n_numbered)):
            self._lost_reply(i)
        self._advance_low()

    def _match_ack(self, tx, reply):
        """`ok N:<last line>` names the line it answers: replies lost on the way back show up
        as a number beyond the front line, a late reply as one before it."""
        n_ack = _int(reply.tokens["N"])
        if n_ack is None:
            return tx
        while self.num[tx.idx] < n_ack and self.inflight:
            self._lost_reply(tx.idx)
            tx = self.inflight.popleft()
        if self.num[tx.idx] != n_ack or self.done[tx.idx]:
            self.inflight.appendleft(tx)
            self.link._publish(reply)  # a late reply to a line already settled
            return None
        return tx

    def _finish(self, idx, reply):
        reply.data, self.data = self.data, []
        if self.done[idx]:
            if self.replies[idx] is None and reply.ok:  # its reply was counted lost: here it is
                self.replies[idx] = reply
                self.result.lost_replies -= 1
            return
        self.done[idx] = True
        self.n_done += 1
        self.replies[idx] = reply
        self._advance_low()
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

    def _rewind(self, n):
        """The kernel wants line n next: everything before it arrived; after the lines in
        flight have drained, send again from n."""
        idx = self._index_of(n)
        count = self.resends_at.get(n, 0) + 1
        self.resends_at[n] = count
        if count > MAX_RESENDS_PER_LINE:
            raise ProtocolViolation(f"the kernel refused line {n} (`{self.cmds[min(idx, len(self.cmds) - 1)]}`) "
                                    f"{count - 1} times; the link is too noisy or the kernel's numbering is off")
        self._accepted_below(n)
        for i in range(idx, self.n_numbered):
            if self.done[i] and self.replies[i] is None:
                self.done[i] = False  # assumed lost-reply, but the kernel says it never took it
                self.n_done -= 1
                self.result.acked -= 1
                self.result.lost_replies -= 1
        self.low = min(self.low, idx)
        if self.credit is not None:  # refused lines took no slot
            self.credit += len(self.inflight) + 1
        self.send_ptr = idx
        self.epoch += 1
        self.result.resends += 1
        self.stale = len(self.inflight)
        if not self.stale:
            self._end_drain()

    def _index_or_none(self, n):
        first = self.num[0]
        if first is None or n is None or not first <= n < first + len(self.cmds):
            return None
        idx = n - first
        return idx if self.num[idx] == n else None

    def _index_of(self, n):
        first = self.num[0]
        last = self.num[self.n_numbered - 1] if self.n_numbered else None
        if first is not None and first <= n <= last:
            return n - first
        if last is not None and n == last + 1:
            return self.n_numbered  # everything sent has arrived; replies were lost
        if self.link.acked_since_sync == 0 and first is not None and not self.n_done:
            # nothing taken since the handshake (so nothing ran): the kernel counts from
            # elsewhere (its M110 number itself, or an M110 that was lost): follow it
            shift = first - n
            self.num = [None if v is None else v - shift for v in self.num]
            self.link.next_n -= shift
            return 0
        raise ProtocolViolation(f"the kernel asked to resend line {n}, which this exchange never sent "
                                f"(lines {first}..{last})")

    def _on_timeout(self):
        """No reply in time: maybe slow, maybe lost. Drain what is in flight (quietly), then
        send again from the first line not acknowledged; the kernel's numbering refuses a
        line it already has and names the one it wants."""
        tx = self.inflight[0]
        if self.link.numbered and self.probes < MAX_PROBES:
            self.probes += 1
            self.result.timeouts += 1
            self.epoch += 1
            self.stale = len(self.inflight)
            return
        t = self.timeouts_s[tx.idx]
        lineno = self.sources[tx.idx] if self.sources else None
        where = f"{self.source_name}:{lineno}: " if self.source_name and lineno else ""
        tries = f" (sent {self.probes + 1} times)" if self.link.numbered else ""
        raise ReplyTimeout(f"{where}no reply to `{self.cmds[tx.idx]}` within {t:g} s{tries}",
                           line=self.cmds[tx.idx], timeout_s=t)

def _int(value):
    try:
        return int(value)
    except (TypeError, ValueError):
        return None
