"""Numbered lines through a noisy link, the stop bound, and 10,000 lines of garbage."""
import random
import threading
import time

import pytest

from redarm.paths import REPO_ROOT as ROOT

from .robot import ARM, assert_jog_goals_within_limits, kernel_or_skip


@pytest.fixture(scope="module")
def robot():
    """The kernel with the joints sampled at 1 kHz, so the stop bound is measured to 1 ms."""
    r = kernel_or_skip(extra_args=["--joint-hz", "1000"])
    yield r
    r.close()


def checksum(text):
    cs = 0
    for ch in text.encode("latin-1"):
        cs ^= ch
    return cs


NOISE = [c for c in range(0x20, 0x7F) if c not in (0x21, 0x3F)] + list(range(0x80, 0x100))


def corrupt(data: bytes, rng, rate):
    """Each byte replaced with probability rate (never by a real-time byte: those act at once)."""
    out = bytearray(data)
    hits = 0
    for i in range(len(out)):
        if rng.random() < rate:
            out[i] = rng.choice([c for c in NOISE if c != out[i]])
            hits += 1
    return bytes(out), hits


def test_numbered_lines_with_one_percent_corruption(robot):
    """Relative moves in check mode: the planned position is the exact sum of what was executed,
    so a line lost, doubled or executed corrupted shows in the final M114."""
    rng = random.Random(11)
    robot.ok("M17")
    robot.ok("G90")
    robot.ok("G0 A0 B0 C0 D0")
    robot.wait_idle()
    robot.ok("M2303 S1")
    robot.ok("G91")
    robot.ok("M110 N0")
    total = [0.0] * 4
    n, sent_bytes, corrupted, resends = 0, 0, 0, 0
    lines = 400
    while n < lines:
        n += 1
        steps = []
        for j in range(4):
            d = round(rng.uniform(0.1, 2.0), 2)
            if total[j] + d > 40 or (total[j] - d > -40 and rng.random() < 0.5):
                d = -d
            steps.append(d)
        body = f"N{n} G0 A{steps[0]:.2f} B{steps[1]:.2f} C{steps[2]:.2f} D{steps[3]:.2f}"
        line = f"{body}*{checksum(body)}"
        while True:
            data, hits = corrupt(line.encode() + b"\n", rng, 0.01)
            corrupted += hits
            sent_bytes += len(data)
            robot.usb.write(data)
            reply = robot.reply(robot.usb, timeout_s=2)
            if reply.final is None:  # the newline itself was hit: end the damaged line
                robot.usb.write(b"\n")
                reply = robot.reply(robot.usb, timeout_s=5)
                while reply.final is not None and "resend" not in reply.final and not reply.ok:
                    reply = robot.reply(robot.usb, timeout_s=1)
            if reply.ok:
                break
            resends += 1
            assert reply.final is not None, f"no reply to line {n}"
            if "resend:" in reply.final:
                want = int(reply.final.split("resend:")[1].split()[0])
                assert want == n, f"asked to resend {want}, we are at {n}: {reply.final}"
            # any other error (bad character, too long): the line was not executed; send again
        for j in range(4):
            total[j] += steps[j]
    r = robot.ok("M114")
    robot.ok("G90")
    robot.ok("M2303 S0")
    pos = dict(t.split(":", 1) for t in next(l for l in r.data if "A:" in l).split() if ":" in t)
    got = [float(pos[k]) for k in "ABCD"]
    print(f"{lines} numbered lines, {sent_bytes} bytes, {corrupted} corrupted, {resends} resends")
    assert corrupted > 0.005 * sent_bytes
    assert all(abs(g - t) < 0.02 for g, t in zip(got, total)), (got, total)


def last_motion_time(robot, since_t):
    robot.trace.poll()
    joints = [e for e in robot.trace.of_kind("joints") if e["t_s"] >= since_t]
    last, prev = since_t, None
    for e in joints:
        if prev is not None and e["deg"] != prev:
            last = e["t_s"]
        prev = e["deg"]
    return last


def stop_latency(robot, how):
    robot.ok("M17")
    robot.ok("G0 A-80 B0 C0 D0")
    robot.wait_idle()
    robot.trace.poll()
    mark = len(robot.trace.events)
    robot.ok("G0 A80 B0 C0 D0 F1200")  # 160 degrees at 20 deg/s: 8 s
    start = robot.trace.wait_for(lambda e: e["kind"] == "joints" and e["deg"][0] > -60, timeout_s=30,
                                 since=mark)
    assert start, f"the move did not start (joints {robot.joints()}, status {robot.status()})"
    before = len(robot.trace.events)
    if how == "!":
        robot.usb.write(b"!")
    else:
        robot.usb.send("M112")
    needle = b"!" if how == "!" else b"M112\n"
    frame = 10 / 117647
    t_cmd = None
    deadline = time.monotonic() + 30
    while t_cmd is None and time.monotonic() < deadline:
        # the bytes may be split over several trace lines: rebuild the stream with byte times
        robot.trace.poll()
        stream = [(e["t_s"] + k * frame, b) for e in robot.trace.events[before:]
                  if e["kind"] == "uart" and e["port"] == "usb" and e["dir"] == "rx"
                  for k, b in enumerate(bytes.fromhex(e["hex"]))]
        data = bytes(b for _, b in stream)
        at = data.find(needle)
        if at >= 0:
            t_cmd = stream[at + len(needle) - 1][0] + frame  # the MCU has the last byte
        else:
            time.sleep(0.05)
    assert t_cmd is not None, f"{how} never reached the MCU (no uart rx in the trace)"
    time.sleep(0.5)
    robot.sim.control("stats")
    t_stop = last_motion_time(robot, t_cmd)
    bus = [e for e in robot.trace.events[before:] if e["kind"] == "uart" and e["port"] == "bus"
           and e["dir"] == "tx" and e["t_s"] >= t_cmd]
    t_bus = bus[0]["t_s"] if bus else None
    angle = robot.joints()[0]
    robot.ok("M999")
    return t_stop - t_cmd, (t_bus - t_cmd) if t_bus else None, angle


def test_stop_byte_and_m112_end_motion_within_bound(robot):
    for how in ("!", "M112"):
        latency, bus, angle = stop_latency(robot, how)
        print(f"{how}: first bus byte {bus * 1000:.2f} ms after the command, last joint motion "
              f"{latency * 1000:.1f} ms after it (1 kHz samples), stopped at A={angle:.1f}")
        assert -60 < angle < 75, f"the arm stopped at A={angle}: not during the move"
        assert latency < 0.030, f"{how} took {latency * 1000:.1f} ms to stop the servos"


def garbage_line(rng):
    kind = rng.random()
    if kind < 0.3:
        return bytes(rng.randrange(256) for _ in range(rng.randrange(1, 40)))
    if kind < 0.5:
        # now and then longer than line_max, to exercise the overflow path
        n = rng.randrange(1, 40) if rng.random() < 0.9 else rng.randrange(90, 200)
        return bytes(rng.choice(range(0x20, 0x7F)) for _ in range(n))
    letters = "GMXYZRABCDFTNPSVLH"
    # not M206 / M569 / M2510: valid values there remap joints to servos, and the limit check
    # below reads the servo targets with the default mapping of config/arm.json
    code = rng.choice(["G0", "G1", "G4", "M280", "M203", "M220", "M2301", "M2302", "M114",
                       "M2300", "M110", "M999", "G91", "G90", "M17", "M2232", "M2303", "G28"])
    words = []
    for _ in range(rng.randrange(0, 4)):
        value = rng.choice([f"{rng.uniform(-1000, 1000):.3f}", "nan", "inf", "-", "1e99",
                            str(rng.randrange(-99999999, 99999999)), "RR", "ZZ", ""])
        words.append(rng.choice(letters) + value)
    return (" ".join([code] + words)).encode()


def test_ten_thousand_lines_of_garbage(robot):
    rng = random.Random(2024)
    robot.ok("M17")
    boots_before = robot.reset_count()
    mark = len(robot.trace.events)
    stop_reader = threading.Event()
    received = []

    def reader():
        while not stop_reader.is_set():
            chunk = robot.usb.ser.read(65536)
            if chunk:
                received.append(chunk)

    t = threading.Thread(target=reader, daemon=True)
    t.start()
    payload = b"".join(garbage_line(rng) + b"\n" for _ in range(10000))
    t0 = time.monotonic()
    for i in range(0, len(payload), 4096):
        robot.usb.ser.write(payload[i:i + 4096])
    # The kernel is slower than the line rate on garbage, and a UART has no flow control: its
    # receive buffer overflows and bytes are lost, as on a real board. So the questions come
    # after the burst has been delivered, not at its end.
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and robot.sim.control("stats")["usb_rx"] < len(payload):
        time.sleep(0.2)
    time.sleep(0.5)
    robot.usb.ser.write(b"\n!")  # a full queue of long dwells legitimately holds the port
    time.sleep(0.2)
    answered = False
    for _ in range(5):  # each line gets one reply; ask again if a reply was for stale input
        robot.usb.ser.write(b"M999\nM115\n")
        t_ask = time.monotonic()
        while time.monotonic() - t_ask < 20 and not answered:
            answered = b"FIRMWARE_NAME:redarm" in b"".join(received[-50:])
            time.sleep(0.1)
        if answered:
            break
    stop_reader.set()
    t.join(2)
    wall = time.monotonic() - t0
    # What the kernel still says (replies to the last garbage, a line the thread read half of)
    # is not the next test's: once the port is quiet, it starts from a clean line.
    robot.usb.drain(0.5)
    text = b"".join(received)
    print(f"10,000 garbage lines ({len(payload)} bytes) answered in {wall:.1f} s wall")
    if b"FIRMWARE_NAME:redarm" not in text:
        artifact = ROOT / "test-artifacts" / "e2e" / "garbage-2024.bin"
        artifact.parent.mkdir(parents=True, exist_ok=True)
        artifact.write_bytes(payload)
        raise AssertionError(f"the kernel no longer answers M115 on USB after the garbage "
                             f"(payload kept in {artifact}); last output: {text[-400:]!r}")
    assert robot.reset_count() == boots_before, "the kernel reset under garbage"
    events = robot.trace.events[mark:]
    assert_jog_goals_within_limits(events)
    z = ARM["z_axis"]
    for e in events:
        if e["kind"] == "pwm" and e["active"] and e["pin"] == "z":
            assert z["pulse_at_min_us"] - 2 <= e["us"] <= z["pulse_at_max_us"] + 2, e


def test_stop_byte_during_a_slow_ik_is_not_held_up(robot):
    """A G0 that needs a type change runs the type check (about 9 ms on the AVR): a `!`
    right behind it ends that IK early, the G0 gets error:26 and nothing of it moves. When the
    loop is still busy with the bus as the newline comes in (up to a pass, ~0.1 ms; the `!` is
    one byte, 87 us, behind), the `!` is taken first: then the G0 is read once the arm is
    stopped and refused with error:16 (or error:26 after @stop, when it had begun before the
    stop). Either way nothing moves and the stop is not held up."""
    robot.usb.drain(0.2)  # a clean line to start from, whatever ran before
    robot.ok("M999")
    robot.ok("M17")
    robot.ok("G0 A17.19 B34.38 C-22.92 D5.73")  # type RL; RL cannot reach X-180 Y-160
    robot.wait_idle()
    time.sleep(0.3)  # the servo models settled, and their samples in the trace
    before_q = robot.joints()
    robot.trace.poll()
    mark = len(robot.trace.events)
    robot.usb.write(b"G0 X-180 Y-160\n!")
    lines = robot.usb.read_until(lambda l: l.startswith("@stop"), 10) or []
    replies = [l for l in lines if l.startswith("ok") or l.startswith("error")]
    if not replies:  # the stop was taken first: the G0's reply follows it
        after = robot.usb.read_until(lambda l: l.startswith("ok") or l.startswith("error"), 5)
        # error:16 when the G0 was read after the stop; error:26 when it had begun (a pass in
        # which it waited) and the stop came before its IK (seen once on a loaded host)
        assert after and after[-1].startswith(("error:16", "error:26")), (lines, after)
    else:
        assert replies[0].startswith("error:26"), lines
    # The trace reaches the file a little after the port's bytes (later still on a loaded
    # host): read it until the @stop line's bytes are in it.
    t_stop = None
    deadline = time.monotonic() + 10
    while t_stop is None and time.monotonic() < deadline:
        time.sleep(0.05)
        robot.trace.poll()
        ev = robot.trace.events[mark:]
        tx = [e for e in ev if e["kind"] == "uart" and e["port"] == "usb" and e["dir"] == "tx"]
        out = b""
        for e in tx:
            out += bytes.fromhex(e["hex"])
            if b"@stop" in out:
                t_stop = e["t_s"]
                break
    assert t_stop is not None
    frame = 10 / 117647
    rx = [(e["t_s"] + k * frame, b) for e in ev if e["kind"] == "uart" and e["port"] == "usb"
          and e["dir"] == "rx" for k, b in enumerate(bytes.fromhex(e["hex"]))]
    t_bang = next(t for t, b in rx if b == ord("!")) + frame
    print(f"@stop {1000 * (t_stop - t_bang):.2f} ms after the '!' reached the MCU")
    # Measured 0.4 to 2.9 ms by run, most of it the error line ahead of @stop on the wire. Without
    # the abort this G0's IK runs on to its end: M2301 X-180 Y-160 from this pose says
    # us:13424 (us:70728 before the type check was in fixed point).
    assert t_stop - t_bang < 0.006, t_stop - t_bang
    time.sleep(0.3)  # the servo models' samples of after the stop, in the trace too
    assert all(abs(a - b) < 0.5 for a, b in zip(robot.joints(), before_q))
    robot.ok("M999")
