"""Client policy of docs/websocket.md: one controller, observers, take-over, rate limits, eviction, fan-out."""
import asyncio
import collections
import logging
import time
from dataclasses import dataclass

from . import framing
from .framing import Rejected, control

log = logging.getLogger("redarm.bridge")


@dataclass
class Policy:
    max_clients: int = 8
    line_max: int = 96
    ping_ms: int = 5000
    timeout_ms: int = 15000
    status_ms: int = 100
    queue_frames: int = 256
    stall_s: float = 2.0
    bucket: float = 50.0
    refill_per_s: float = 50.0
    rejects_to_close: int = 200
    pin: str = ""
    wifi_link: bool = False  # act as the D1 mini: M2700 every 5 s, its replies swallowed


class Client:
    """One WebSocket peer: its bounded outgoing queue (drained by a writer task) and counters."""

    def __init__(self, cid: int, ws, policy: Policy):
        self.id, self.ws, self.policy = cid, ws, policy
        self.name = ""
        self.queue = collections.deque()
        self.wake = asyncio.Event()
        self.dropped = 0
        self.full_since = None
        self.last_rx = time.monotonic()
        self.tokens, self.tokens_t = policy.bucket, time.monotonic()
        self.rejects_in_row = 0
        self.pin_try_t = 0.0
        self.closing = None  # (code, bye code, text) once eviction is decided

    def enqueue(self, frame: str, droppable: bool):
        if droppable and len(self.queue) >= self.policy.queue_frames:
            self.dropped += 1
            if self.full_since is None:
                self.full_since = time.monotonic()
            return
        self.queue.append(frame)
        self.wake.set()

    def take_token(self) -> bool:
        now = time.monotonic()
        self.tokens = min(self.policy.bucket, self.tokens + (now - self.tokens_t) * self.policy.refill_per_s)
        self.tokens_t = now
        if self.tokens < 1.0:
            return False
        self.tokens -= 1.0
        return True

    async def writer(self):
        """Sends queued frames in order; reports drops once the queue has room again."""
        while self.closing is None:
            if not self.queue:
                self.wake.clear()
                await self.wake.wait()
                continue
            frame = self.queue.popleft()
            await self.ws.send_str(frame)
            if self.full_since is not None and len(self.queue) < self.policy.queue_frames // 2:
                self.full_since = None
                if self.dropped:
                    n, self.dropped = self.dropped, 0
                    self.queue.append(control("warn", code="dropped", count=n,
                                              text=f"{n} Mega lines dropped: this client read too slowly"))


class Hub:
    """Routes frames between clients and the Mega link; owns seq, the controller and evictions."""

    def __init__(self, policy: Policy, link, bridge_kind: str = "host"):
        self.policy, self.link, self.kind = policy, link, bridge_kind
        self.clients = {}
        self.controller = None
        self.next_id = 1
        self.seq = 0
        self.last_status = None
        self.last_status_t = 0.0
        self.evict_cb = lambda client: None  # set by the server: closes the socket
        # who wrote each line still awaiting its one final reply (docs/protocol.md): the
        # bridge's own lines (M2700) get their replies swallowed, as the D1 does
        self.awaiting = collections.deque()

    # --- membership
    def full(self) -> bool:
        return len(self.clients) >= self.policy.max_clients

    def add(self, ws) -> Client:
        c = Client(self.next_id, ws, self.policy)
        self.next_id += 1
        self.clients[c.id] = c
        if self.controller is None and not self.policy.pin:
            self.controller = c.id
        c.enqueue(control(
            "hello", proto="redarm-ws", version=1, bridge=self.kind, client=c.id,
            role=self.role_of(c), controller=self.controller, clients=len(self.clients),
            max_clients=self.policy.max_clients, line_max=self.policy.line_max, seq=self.seq,
            mega=self.link.state, mega_text=self.link.state_text, ping_ms=self.policy.ping_ms,
            timeout_ms=self.policy.timeout_ms, status_ms=self.policy.status_ms,
            pin=bool(self.policy.pin), status=self.last_status), droppable=False)
        self.announce_roles()
        log.info("client %d connected (%d now)", c.id, len(self.clients))
        return c

    def remove(self, c: Client):
        if self.clients.pop(c.id, None) is None:
            return
        if self.controller == c.id:
            self.controller = None
        c.closing = c.closing or (1000, "gone", "")  # stops its writer
        c.wake.set()
        self.announce_roles()
        log.info("client %d left (%d now)", c.id, len(self.clients))

    def role_of(self, c: Client) -> str:
        return "control" if self.controller == c.id else "observe"

    def announce_roles(self):
        for c in self.clients.values():
            c.enqueue(control("role", role=self.role_of(c), controller=self.controller,
                              clients=len(self.clients)), droppable=False)

    def evict(self, c: Client, code: int, bye: str, text: str):
        if c.closing is None:
            log.info("client %d evicted: %s", c.id, text)
            c.queue.clear()
            c.closing = (code, bye, text)
            c.wake.set()
            self.evict_cb(c)

    # --- from clients
    def on_binary(self, c: Client):
        self._reject(c, Rejected("binary", "binary frames are not accepted; send text lines"), None)

    def on_text(self, c: Client, frame: str):
        c.last_rx = time.monotonic()
        if frame == "!":  # stop: from anyone, never rate-limited, ahead of everything
            self._to_mega_realtime(c, "!")
            return
        if not c.take_token():
            self._reject(c, Rejected("flood", "too many frames: at most "
                                     f"{self.policy.refill_per_s:.0f} per second"), frame)
            return
        try:
            if framing.is_control(frame):
                self._on_control(c, framing.parse_control(frame))
            elif frame == "?":
                self._to_mega_realtime(c, "?")
            else:
                line = framing.check_line(frame, self.policy.line_max)
                if line:
                    self._to_mega_line(c, line)
            c.rejects_in_row = 0
        except Rejected as rej:
            self._reject(c, rej, frame)

    def _reject(self, c: Client, rej: Rejected, frame):
        c.rejects_in_row += 1
        fields = {"code": rej.code, "text": rej.text}
        if frame is not None:
            fields["line"] = frame[:64]
        c.enqueue(control("error", **fields), droppable=False)
        if c.rejects_in_row > self.policy.rejects_to_close:
            self.evict(c, 4002, "flood", f"{c.rejects_in_row} rejected frames in a row")

    def _on_control(self, c: Client, msg: dict):
        kind = msg["type"]
        if kind == "ping":
            c.enqueue(control("pong", id=msg.get("id")), droppable=False)
        elif kind == "pong":
            pass
        elif kind == "hello":
            c.name = str(msg.get("name", ""))[:24]
        elif kind == "take":
            if self.policy.pin:
                now = time.monotonic()
                if now - c.pin_try_t < 1.0:
                    raise Rejected("bad_pin", "one PIN attempt per second")
                c.pin_try_t = now
                if str(msg.get("pin", "")) != self.policy.pin:
                    raise Rejected("bad_pin", "wrong or missing PIN")
            if self.controller != c.id:
                self.controller = c.id
                self.announce_roles()
        elif kind == "release":
            if self.controller == c.id:
                self.controller = None
                self.announce_roles()
        else:
            raise Rejected("bad_control", f"unknown control type {kind!r}")

    def _to_mega_realtime(self, c: Client, byte: str):
        if not self.link.write_realtime(byte, drop_pending=(byte == "!")):
            raise_or = Rejected("mega_absent", f"the Mega's port is not open ({self.link.state_text})")
            self._reject(c, raise_or, byte)
            return
        self.broadcast(control("tx", client=c.id, line=byte))

    def _to_mega_line(self, c: Client, line: str):
        if self.controller != c.id:
            who = f"client {self.controller} has control" if self.controller else "control is free"
            raise Rejected("not_controller", f"{who}; send take first")
        if not self.link.is_open:
            raise Rejected("mega_absent", f"the Mega's port is not open ({self.link.state_text})")
        if not self.link.write_line(line):
            raise Rejected("queue_full", "the bridge's buffer toward the Mega is full; send again after the next reply")
        self._awaits("client")
        self.broadcast(control("tx", client=c.id, line=line))

    def _awaits(self, owner: str):
        if len(self.awaiting) > 64:  # a Mega that stopped answering: forget, do not swallow wrongly
            self.awaiting.clear()
        self.awaiting.append(owner)

    def send_own_line(self, line: str) -> bool:
        """A line of the bridge itself (not echoed; its reply is not pushed to clients)."""
        if self.link.is_open and self.link.write_line(line):
            self._awaits("bridge")
            return True
        return False

    def wifi_link_line(self) -> str:
        return f"M2700 S{2 if self.clients else 1} C{len(self.clients)}"

    # --- from the Mega
    def on_mega_line(self, line: str):
        if line.startswith("@boot"):
            self.awaiting.clear()  # a reset forgets every line in flight
        elif (line == "ok" or line.startswith("ok ") or line.startswith("error:")) and self.awaiting:
            if self.awaiting.popleft() == "bridge":
                return
        self.seq = (self.seq + 1) % (1 << 32)
        if line.startswith("@status"):
            self.last_status, self.last_status_t = line, time.monotonic()
        frame = framing.line_frame(self.seq, line)
        for c in self.clients.values():
            c.enqueue(frame, droppable=True)

    def on_mega_state(self, state: str, text: str):
        if state == "absent":
            self.awaiting.clear()
        self.broadcast(control("mega", state=state, text=text))

    def on_mega_cut(self):
        self.broadcast(control("warn", code="mega_line_cut",
                               text=f"a Mega line over {framing.MEGA_LINE_CUT} bytes was cut"))

    def broadcast(self, frame: str):
        for c in self.clients.values():
            c.enqueue(frame, droppable=False)

    # --- timers (called by the server's housekeeping task)
    def tick(self, now: float, ping_due: bool, ping_id: int):
        for c in list(self.clients.values()):
            if now - c.last_rx > self.policy.timeout_ms / 1000:
                self.evict(c, 4000, "timeout", f"nothing received for {self.policy.timeout_ms} ms")
            elif c.full_since is not None and now - c.full_since > self.policy.stall_s:
                self.evict(c, 4001, "stalled", f"send queue full for {self.policy.stall_s:.0f} s")
            elif ping_due:
                c.enqueue(control("ping", id=ping_id), droppable=False)

    def status_poll_due(self, now: float) -> bool:
        return bool(self.clients) and self.link.is_open and \
            now - max(self.last_status_t, self.link.last_poll) >= self.policy.status_ms / 1000
