"""The client policy alone (no sockets): a stalled reader loses lines, sees the gap, and is evicted."""
import asyncio
import json
import time

from redarm.bridge.framing import LineAssembler, Rejected, check_line
from redarm.bridge.hub import Hub, Policy


class FakeLink:
    state, state_text, is_open, last_poll = "up", "fake", True, 0.0

    def __init__(self):
        self.lines, self.rt = [], []

    def write_line(self, line):
        self.lines.append(line)
        return True

    def write_realtime(self, b, drop_pending=False):
        self.rt.append(b)
        return True


class StuckWs:
    """send_str never completes until released: a browser that stopped reading."""

    def __init__(self):
        self.sent = []
        self.gate = asyncio.Event()

    async def send_str(self, s):
        await self.gate.wait()
        self.sent.append(s)


def test_stalled_client_drops_lines_then_is_evicted():
    async def run():
        hub = Hub(Policy(queue_frames=16, stall_s=0.2), FakeLink())
        evicted = []
        hub.evict_cb = evicted.append
        slow_ws, fast_ws = StuckWs(), StuckWs()
        fast_ws.gate.set()
        slow, fast = hub.add(slow_ws), hub.add(fast_ws)
        tasks = [asyncio.create_task(slow.writer()), asyncio.create_task(fast.writer())]
        for i in range(100):
            hub.on_mega_line(f"@status state:idle X:{i}")
            await asyncio.sleep(0)
        assert slow.dropped > 0 and fast.dropped == 0
        got = [int(f.split()[0]) for f in fast_ws.sent if not f.startswith("{")]
        assert got == list(range(1, 101))
        hub.tick(time.monotonic() + 0.3, False, 0)
        assert evicted == [slow] and slow.closing[0] == 4001
        for t in tasks:
            t.cancel()
    asyncio.run(run())


def test_slow_client_that_recovers_gets_a_dropped_warning():
    async def run():
        hub = Hub(Policy(queue_frames=8, stall_s=5), FakeLink())
        ws = StuckWs()
        c = hub.add(ws)
        task = asyncio.create_task(c.writer())
        for i in range(40):
            hub.on_mega_line(f"line {i}")
        ws.gate.set()
        for _ in range(200):
            await asyncio.sleep(0)
        warns = [json.loads(f) for f in ws.sent if f.startswith("{") and '"warn"' in f]
        seqs = [int(f.split()[0]) for f in ws.sent if not f.startswith("{")]
        assert warns and warns[0]["code"] == "dropped" and warns[0]["count"] == 40 - len(seqs)
        hub.on_mega_line("after")
        for _ in range(20):
            await asyncio.sleep(0)
        seqs = [int(f.split()[0]) for f in ws.sent if not f.startswith("{")]
        assert seqs[-1] == 41 and seqs[-2] < 40, "a jump in seq: the gap the UI shows"
        task.cancel()
    asyncio.run(run())


def test_check_line_rules():
    assert check_line("G0 X1\n", 96) == "G0 X1"
    assert check_line("   ", 96) == ""
    for bad, code in [("a\nb", "multi_line"), ("\t", "not_ascii"), ("x" * 96, "too_long")]:
        try:
            check_line(bad, 96)
            raise AssertionError(bad)
        except Rejected as r:
            assert r.code == code


def test_line_assembler_cuts_and_escapes():
    a = LineAssembler(cut=8)
    lines, cuts, noise = a.feed(b"ok\r\n\xff\x00ab\n" + b"x" * 20 + b"\nok\n")
    assert lines[0] == "ok" and lines[1] == "\\xFF\\x00ab"
    assert cuts == 1 and lines[2] == "x" * 8 and lines[3] == "ok" and noise == 2
