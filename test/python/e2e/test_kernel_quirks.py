"""Kernel behaviours that used to be wrong: fresh measured joints after M400, polls (and so fault
detection) while M400 waits, M112's brake reaching a servo that missed it, the stack an
unreachable target took. (The sequence clear
that blocked the loop is tested natively, test_protocol_kernel: simavr writes EEPROM bytes
at once, where the chip takes 3.4 ms.)"""
import time



def tokens(line):
    return dict(t.split(":", 1) for t in line.split() if ":" in t)


def m114(robot):
    r = robot.ok("M114")
    return tokens(" ".join(r.data + [r.final]))


def test_m114_after_m400_reports_where_the_servos_ended(robot):
    robot.ok("M999")
    robot.ok("M17")
    robot.ok("G0 A0 B0 C0 D0")
    robot.wait_idle()
    for target in ([60, -45, 30, -20], [-30, 40, -50, 25], [0, 0, 0, 0]):
        robot.ok("G0 A%d B%d C%d D%d" % tuple(target))
        robot.ok("M400")  # at once: the servos are still on their way when it arrives
        t = m114(robot)
        measured = [float(t["M" + k]) for k in "ABCD"]
        # half a servo count (0.325 deg) of quantisation, and the model's own settling
        assert all(abs(m - q) <= 0.5 for m, q in zip(measured, target)), (target, measured)


def test_a_fault_during_a_move_is_caught_while_m400_waits(robot):
    robot.ok("M999")
    robot.ok("M17")
    robot.ok("M220 S10")  # 30 deg/s: the move below takes 2 s
    try:
        robot.ok("G0 A-30 B-30 C-30 D-30")
        robot.wait_idle()
        robot.ok("G0 A30 B30 C30 D30")
        robot.usb.send("M400")
        time.sleep(0.2)
        robot.sim.control("servo 1 overload")
        reply = robot.reply(robot.usb, timeout_s=20)
        # The status polls go on while M400 waits, so the overload stops the move and the
        # waiting M400 gets an error instead of an ok at the end of the move.
        assert reply.code in (17, 26), reply
        fault = [e for e in robot.events if e[1].startswith("@fault")]
        assert fault, robot.events
    finally:
        robot.sim.control("servo 1 clear")
        robot.ok("M999")
        robot.ok("M220 S100")


def brake_writes(events, servo_id, after_t_s):
    """RAM_WRITE torque = Brake (0x40) packets to servo_id sent after after_t_s."""
    stream = []
    for e in events:
        if e["kind"] == "uart" and e["port"] == "bus" and e["dir"] == "tx" and e["t_s"] > after_t_s:
            stream += list(bytes.fromhex(e["hex"]))
    n, i = 0, 0
    while i + 10 <= len(stream):
        if stream[i:i + 2] == [0xFF, 0xFF] and stream[i + 2] == 10 and stream[i + 3] == servo_id \
                and stream[i + 4] == 0x03 and stream[i + 7:i + 10] == [0x34, 0x01, 0x40]:
            n += 1
            i += 10
        else:
            i += 1
    return n


def test_m112_brake_reaches_a_servo_that_missed_it(robot):
    robot.ok("M999")
    robot.ok("M17")
    robot.ok("G0 A0 B0 C0 D0")
    robot.wait_idle()
    robot.sim.control("servo 3 disconnect on")  # a loose cable: it hears nothing
    robot.ok("M112")
    time.sleep(0.4)
    t_back = robot.sim.control("servo 3 disconnect off")["t_s"]
    deadline = time.monotonic() + 10
    n = 0
    while time.monotonic() < deadline and n == 0:
        time.sleep(0.2)
        robot.trace.poll()
        n = brake_writes(robot.trace.events, 3, t_back)
    assert n >= 1, "no Brake sent to servo 3 once it could hear again"
    r = robot.ok("M122")
    servo3 = next(l for l in r.data if l.startswith("servo joint:3"))
    assert "torque:0x40" in servo3, servo3  # read back as braked
    robot.ok("M999")


def test_an_unreachable_target_leaves_the_stack_its_margin(robot):
    """A G0 that no type can reach: the fixed-point selector finds nothing and the float one
    says why (its global path, the deepest float code). Its frames and those of the callers
    that had inlined theirs used to add up to within 148 bytes of the static data (M122's
    paint count; the harness named the calls). Now the margin stays over 1,000 bytes."""
    robot.ok("M999")
    robot.ok("M17")
    robot.ok("G0 A0 B0 C0 D0")
    robot.wait_idle()
    r = robot.cmd("G0 X-314.8 Y107")
    assert r.code == 13, r  # outside the joint limits
    margin = int(tokens(" ".join(robot.ok("M122").data))["stack_margin"])
    # measured: 1,287 bytes (148 before the float selector's searches went out of line)
    assert margin > 1000, margin


def test_m112_acts_when_it_arrives_not_when_the_lines_ahead_have_run(robot):
    """M112 behind a full queue of dwells, held ones and an M400: its bytes stop the arm as
    they come in (Marlin's emergency parser); it used to wait its turn, 3 s and more here.
    Its own line then answers ok once, after the lines ahead of it, with one @stop."""
    robot.ok("M999")
    robot.ok("M17")
    n_dwell = int(robot.status()["Q"]) + 3
    robot.usb.send("\n".join(["G4 P3000"] * n_dwell + ["M400"]))
    time.sleep(0.5)
    finals = []
    while True:
        r = robot.reply(robot.usb, timeout_s=0.3)
        if r.final is None:
            break
        finals.append(r.final)
    n_before = len(finals)
    assert n_before < n_dwell, finals  # the queue is full: the rest are held
    sent = time.monotonic()
    robot.usb.send("M112")
    stop = robot.usb.read_until(lambda l: l.startswith("@stop"), 2.0)
    assert stop and "reason:M112" in stop[-1], stop
    assert time.monotonic() - sent < 0.5
    while len(finals) < n_dwell + 2:
        r = robot.reply(robot.usb, timeout_s=10)
        assert r.final is not None, finals
        finals.append(r.final)
    assert finals[-1].startswith("ok"), finals  # M112's own line
    held = finals[n_before:n_dwell]
    assert held and all(f.startswith("error:16") for f in held), finals  # refused, not run
    assert robot.status()["state"] == "stopped"
    assert robot.usb.read_until(lambda l: l.startswith("@stop"), 0.5) is None  # one stop
    robot.ok("M999")


def test_m112_in_a_numbered_line_and_not_in_lookalikes(robot):
    robot.ok("M999")
    robot.ok("M17")
    for line in ("M1120", "G4 P1 ; M112", "M11 2", "(M112)"):
        robot.cmd(line)
        assert robot.status()["state"] != "stopped", line
    robot.ok("M110 N6")
    line = "N7 M112"
    cs = 0
    for ch in line:
        cs ^= ord(ch)
    assert robot.cmd("%s*%d" % (line, cs)).ok
    assert robot.status()["state"] == "stopped"
    robot.ok("M999")


def test_a_move_too_slow_for_the_executor_is_refused_on_its_line(robot):
    """F far too low for a move's length (over 10 minutes) used to get ok, then stop the arm
    mid-way (@error code:10, @stop); F0.005 on 6 degrees (1,200 minutes) ran with its times
    wrapped. Now the line gets error:10, nothing is queued and nothing moves."""
    robot.ok("M999")
    robot.ok("M17")
    robot.ok("G0 X100 Y150")
    robot.wait_idle()
    before = robot.joints()
    a6 = "A%.2f" % (float(robot.status()["A"]) + 6)  # 6 degrees away
    for line in ("G1 X200 Y0 F0.001", "G1 A20 F0.001", "G1 %s F0.005" % a6, "G0 X150 Y100 F0.001"):
        r = robot.cmd(line)
        if line.startswith("G0"):
            assert r.ok, (line, r)  # G0 runs at the joints' M203 speeds: F is only modal
            robot.wait_idle()
            robot.ok("G0 X100 Y150 F3000")
            robot.wait_idle()
            continue
        assert r.code == 10, (line, r)
        s = robot.status()
        assert s["state"] == "holding", (line, s)  # not moving, not stopped
    after = robot.joints()
    assert all(abs(a - b) < 0.4 for a, b in zip(before, after)), (before, after)
    r = robot.cmd("G1 %s F1" % a6)  # 6 degrees at 1 deg/min: 6 minutes, accepted
    assert r.ok, r
    robot.ok("M112")  # no need to wait 6 minutes
    robot.ok("M999")


def test_after_a_stop_the_reported_pose_is_where_the_servos_hold(robot):
    """`!` mid-move: the servos hold where they are, which the pose estimate trails by up to
    a degree or so at speed. M114 and @status showed the estimate (A:13.51 with the servo at
    13.97) until M999; now the planned pose follows the servos' reads once they are at rest."""
    robot.ok("M999")
    robot.ok("M17")
    robot.ok("G0 A0 B0 C0 D0")
    robot.wait_idle()
    robot.ok("G1 A90 F3000")  # 50 deg/s
    deadline = time.monotonic() + 5.0  # the stop goes out once the move is under way,
    while float(robot.status()["A"]) < 10.0:  # whatever the host's load does to timing
        assert time.monotonic() < deadline, "the move did not start"
    robot.usb.write(b"!")
    assert robot.usb.read_until(lambda l: l.startswith("@stop"), 2.0)
    time.sleep(0.6)
    t = m114(robot)
    planned = [float(t[k]) for k in "ABCD"]
    measured = [float(t["M" + k]) for k in "ABCD"]
    assert 5.0 < planned[0] < 85.0, t  # stopped part way
    assert all(abs(p - m) <= 0.33 for p, m in zip(planned, measured)), t  # a count
    assert robot.status()["A"] == t["A"]
    robot.ok("M999")


def test_numbers_with_many_places_and_huge_angles_neither_hang_nor_mislead(robot):
    """"R0." with 32 zeros and a 1 read as inf (10^n overflowed), whose 2 pi wrap never ended:
    the watchdog reset the Mega. R9999999 took 28,000 wrap steps (0.4 s, the jogs held up).
    "A0.0500000000" read 0.35. Now: the value as written, |R| over 3600 is error:10."""
    robot.ok("M999")
    robot.ok("M17")
    resets = robot.reset_count()
    tiny = "0." + "0" * 32 + "1"
    assert robot.cmd("G0 X200 Y100 R" + tiny, timeout_s=5).ok
    assert robot.cmd("M2301 X200 Y100 R" + tiny, timeout_s=5).ok
    for line in ("M2301 X200 Y100 R9999999", "G0 X200 Y100 R3601", "G1 X210 Y100 R-9999999"):
        assert robot.cmd(line, timeout_s=5).code == 10, line
    robot.ok("G0 X200 Y100 R720")  # two turns: the same pose as R0
    robot.ok("G0 A0.0500000000 B0 C0 D0")
    robot.wait_idle()
    assert m114(robot)["A"] == "0.05"
    robot.trace.poll()
    assert robot.reset_count() == resets


def test_what_m503_prints_is_taken_back(robot):
    """M503's M203 line (300.0 deg/s, the arm's limit) got error:10: the limit is 5.23598776
    rad/s in degrees, 299.99997 in float. Every line M503 prints now reads back with ok."""
    robot.ok("M502")
    lines = [l for l in robot.ok("M503").data if l[:1] in ("G", "M")]
    assert any(l.startswith("M203") for l in lines), lines
    for line in lines:
        assert robot.cmd(line).ok, line
    assert [l for l in robot.ok("M503").data if l[:1] in ("G", "M")] == lines
    robot.ok("M502")
    robot.ok("M17")
