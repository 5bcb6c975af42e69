"""Both command ports at once, and a host that ignores flow control: what is lost, and said."""
import random
import re
import threading

from .robot import kernel_or_skip


def a_of(reply):
    """Joint A of an M114 reply."""
    line = next(l for l in reply.data if " A:" in l)
    return float(dict(t.split(":", 1) for t in line.split() if ":" in t)["A"])


def test_an_overrun_is_reported_on_the_line_that_lost_bytes_not_an_earlier_one(robot):
    """A host that streams past the queue: 48 moves queue, the 49th is held, the receive ring
    (255 bytes) fills behind it and the rest of the burst is lost. Every line that arrived
    whole runs; the line in which the bytes were lost (ended by the host's next newline) gets
    error:25. The overflow used to be charged to the line the loop read next after the loss,
    an intact one from 255 bytes earlier (refused), while the damaged one ran: in a burst on a
    busy port, `M2302 A<n>.5` lines brought an ok for R:5.00, a line nobody sent."""
    robot.usb.drain(0.2)
    robot.ok("M999")
    robot.ok("M17")
    robot.ok("G90")
    robot.ok("G0 A0 B0 C0 D0")
    robot.wait_idle()
    robot.ok("G91")
    a0 = a_of(robot.ok("M114"))
    step = "G0 A0.25\n"
    burst = 120  # 1,080 bytes: 48 queued, one held, 255 in the ring, the rest lost
    # One write: the bytes reach the MCU at the line rate, in simulated time, behind the dwell.
    robot.usb.write(b"G4 P1000\n" + step.encode() * burst)
    first = robot.reply(robot.usb)
    assert first.ok, first
    replies = []
    while True:  # the replies to every payload line that arrived whole, in order
        r = robot.reply(robot.usb, timeout_s=5)
        if r.final is None:
            break
        replies.append(r.final)
    robot.usb.write(b"\n")  # ends the line in which bytes were lost
    last = robot.reply(robot.usb)
    after = robot.cmd(step.strip())  # the next line recovers
    robot.ok("G90")
    robot.wait_idle()
    moved = a_of(robot.ok("M114")) - a0
    overruns = int(re.search(r"port usb .*overruns:(\d+)",
                             "\n".join(robot.ok("M122").data)).group(1))
    oks = sum(1 for f in replies if f.startswith("ok"))
    print(f"{len(replies)} replies to {burst} lines ({oks} ok), then {last.final!r}; "
          f"{overruns} bytes lost; A moved {moved:.2f}")
    assert overruns > 0, "the burst did not overrun the ring: the test proves nothing"
    assert 48 + 20 < len(replies) < burst, replies
    assert all(f.startswith("ok") for f in replies), [f for f in replies if not f.startswith("ok")]
    assert last.final.startswith("error:25"), last
    assert after.ok, after
    assert abs(moved - 0.25 * (oks + 1)) < 0.01, (moved, oks)


NOISE = [c for c in range(0x20, 0x7F) if c not in (0x21, 0x3F)] + list(range(0x80, 0x100))
WELL_FORMED = re.compile(r"^(ok( [A-Z]+:\S+)*|error:\d+ (resend:\d+ )?[a-z].*|"
                         r"@(status|busy|stop|error|warn|fault|boot) \S.*)$")


def numbered(n, cmd):
    body = f"N{n} {cmd}"
    cs = 0
    for ch in body.encode():
        cs ^= ch
    return f"{body}*{cs}"


def corrupt(line, rng, rate):
    """A line's bytes with some replaced by noise (never by a line end or a real-time byte:
    every line still gets one reply, so the host needs no timeout)."""
    out = bytearray(line.encode())
    for i in range(len(out)):
        if rng.random() < rate:
            out[i] = rng.choice([c for c in NOISE if c != out[i]])
    return bytes(out)


def stream_numbered(robot, name, seed, lines, window, result):
    """A Marlin-style host: up to `window` numbered dwells in flight, each reply matched to the
    oldest line in flight; on error:<n> resend:<m>, once per error burst, it goes back to m."""
    rng = random.Random(seed)
    port = robot.port(name)
    acked, next_n, epoch, resends = 0, 1, 0, 0
    inflight = []  # (n, epoch)
    while acked < lines:
        while next_n <= lines and len(inflight) < window:
            data = corrupt(numbered(next_n, f"G4 P{rng.randrange(50, 100)}"), rng, 0.03)
            port.write((b"?" if rng.random() < 0.2 else b"") + data + b"\n")
            result.setdefault(name + "_sent", []).append(data)
            inflight.append((next_n, epoch))
            next_n += 1
        reply = robot.reply(port)
        assert reply.final is not None, (name, acked, inflight)
        n, e = inflight.pop(0)
        if reply.ok:
            assert e == epoch and n == acked + 1, (name, n, e, epoch, acked, reply.final)
            acked = n
            result.setdefault(name + "_q", []).append(int(reply.tokens()["Q"]))
            continue
        assert "resend:" in reply.final, (name, n, reply.final, port.log[-12:])
        want = int(reply.final.split("resend:")[1].split()[0])
        assert want == acked + 1, (name, reply.final, acked)
        if e == epoch:  # the first error of a burst: resend from there, once
            epoch, next_n, resends = epoch + 1, want, resends + 1
    result[name] = resends


def test_both_ports_stream_numbered_lines_through_corruption_with_reports(robot):
    """Both ports stream numbered dwells at once, each with its own N sequence, a window of 4
    lines and 3 % of its bytes corrupted on the wire, `?` between lines and M154 at 10 Hz, the
    queue full throughout. Each port's resend requests name its own next line; every line runs
    exactly once (the move count); no line on either port is broken by another."""
    robot.usb.drain(0.2)
    robot.wifi.drain(0.2)
    for line in ("M999", "M17", "G90", "M2304 S1"):
        robot.ok(line)
    for name in ("usb", "wifi"):
        robot.ok("M110 N0", port=name)
    before = int(robot.status()["P"])
    robot.ok_repeated("G4 P100", 48)  # a full queue to start with
    logs = {name: len(robot.port(name).log) for name in ("usb", "wifi")}
    robot.ok("M154 S0.1")
    result = {}
    hosts = [threading.Thread(target=stream_numbered, args=(robot, n, s, 60, 4, result))
             for n, s in (("usb", 5), ("wifi", 6))]
    for h in hosts:
        h.start()
    for h in hosts:
        h.join(300)
    robot.ok("M154 S0")
    robot.ok("M2304 S0")
    robot.wait_idle()
    executed = int(robot.status()["P"]) - before
    print(f"resends usb {result.get('usb')} wifi {result.get('wifi')}; {executed} moves; "
          f"min Q usb {min(result.get('usb_q', [-1]))} wifi {min(result.get('wifi_q', [-1]))}")
    assert "usb" in result and "wifi" in result, result  # both hosts finished
    assert result["usb"] > 0 and result["wifi"] > 0, result
    assert executed == 48 + 2 * 60, executed
    assert min(result["usb_q"]) == 0 and min(result["wifi_q"]) == 0, "the queue never filled"
    for name in ("usb", "wifi"):
        lines = robot.port(name).log[logs[name]:]
        assert sum(l.startswith("@status") for l in lines) > 5, name
        bad = [l for l in lines if not WELL_FORMED.match(l)]
        assert not bad, (name, bad[:5])
