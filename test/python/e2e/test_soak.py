"""Random commands of the whole table on both command ports at once, against the real ELF."""
import random
import threading
import time

from .robot import FINAL, PROTOCOL, assert_jog_goals_within_limits, jog_targets

# Calibration and IDs change what a joint's count means (and IDs make the servos silent):
# left out, so that every S_JOG goal can be checked against the joints' limits.
CALIBRATION = {"M206", "M569", "M2510"}
BAD_NUMBERS = ["nan", "inf", "-inf", "1e39", "-0", "", "1.2.3", "0x10", "+5", "99999999999"]


def clean_state(robot):
    """The kernel's modes back to their defaults (random lines set them: check mode, G91,
    M220's factor, periodic reports...), on both ports' behalf; settings to the defaults."""
    for line in ("M999", "M2303 S0", "G90", "M220 S100", "M154 S0", "M113 S2", "M2300 TANY",
                 "M2304 S0", "M502"):
        robot.ok(line)


def random_value(rng, code, word):
    if word["type"] == "type":
        return rng.choice(["RR", "RL", "LR", "LL", "ANY", "KEEP", "XX"])
    if word["type"] == "int":
        return str(rng.randint(-2, 12))
    if rng.random() < 0.04:
        return rng.choice(BAD_NUMBERS)
    if code == "G4":  # short dwells: a long one legitimately holds a port
        return f"{rng.uniform(0, 300 if word['letter'] == 'P' else 0.3):.1f}"
    if word["unit"] == "mm/min":  # at least 500 mm/min: a slow line would hold M400 for minutes
        return f"{rng.uniform(-100, 20000) if rng.random() < 0.1 else rng.uniform(500, 20000):.0f}"
    span = {"mm": 400, "deg": 200}.get(word["unit"], 300)
    return f"{rng.uniform(-span, span):.{rng.randint(0, 4)}f}"


def random_line(rng, commands):
    c = rng.choice(commands)
    parts = [c["code"]] + [w["letter"] + random_value(rng, c["code"], w) for w in c["words"]
                           if rng.random() < 0.5]
    if rng.random() < 0.03:
        parts.append(rng.choice(["Q5", "X", ";comment", "(paren)", "*12"]))
    return " ".join(parts)


def test_random_commands_on_both_ports_at_once(robot):
    """Two hosts, each sending random lines of the command table (numbers out of range, NaN,
    unknown words, type names) with `!`, `?` and M999 between them, each line on the last
    one's reply. Every line gets one final reply, nothing resets, every S_JOG goal is within
    the joints' limits, and the kernel still answers afterwards."""
    commands = [c for c in PROTOCOL["commands"] if c["code"] not in CALIBRATION]
    robot.ok("M17")
    robot.trace.poll()
    mark, boots = len(robot.trace.events), robot.reset_count()
    sent, answered, unanswered = {}, {}, []

    def host(name, rng, until):
        port = robot.port(name)
        sent[name] = answered[name] = 0
        # 600 lines a port (about 15 s here), or a minute on a slow host
        while sent[name] < 600 and time.monotonic() < until:
            r = rng.random()
            if r < 0.02:
                port.write(b"!")
                time.sleep(0.05)
                continue
            if r < 0.05:
                port.write(b"?")
                continue
            line = "M999" if r < 0.1 else random_line(rng, commands)
            port.send(line)
            sent[name] += 1
            if port.read_until(lambda s: bool(FINAL.match(s)), 30) is None:
                unanswered.append((name, line))
                return
            answered[name] += 1

    until = time.monotonic() + 60
    hosts = [threading.Thread(target=host, args=(n, random.Random(7 + i), until))
             for i, n in enumerate(("usb", "wifi"))]
    for h in hosts:
        h.start()
    for h in hosts:
        h.join(60)
    robot.trace.poll()
    events = robot.trace.events[mark:]
    jogs = jog_targets(events)
    print(f"soak: lines sent {sent}, answered {answered}, {len(jogs)} S_JOG goals")
    assert not unanswered, unanswered
    assert sent == answered and min(sent.values()) > 300, (sent, answered)
    assert robot.reset_count() == boots, "the kernel reset"
    assert not [e for e in events if e["kind"] == "crash"]
    moved = len(assert_jog_goals_within_limits(events))
    assert moved > 40, moved  # the random moves did move the arm
    for name in ("usb", "wifi"):
        port = robot.port(name)
        port.write(b"!")
        time.sleep(0.1)
        port.drain(0.3)
        robot.ok("M999", port=name)
        assert robot.ok("M115", port=name).data[0].startswith("FIRMWARE_NAME:redarm")
    clean_state(robot)  # what the random lines set is not the next test's


def calibration(robot):
    """The zero offsets (deg) and directions the kernel works with now (M503)."""
    zero = dirs = None
    for line in robot.ok("M503").data:
        if line.startswith("M206"):
            zero = [float(t[1:]) for t in line.split()[1:]]
        elif line.startswith("M569"):
            dirs = [float(t[1:]) for t in line.split()[1:]]
    return zero, dirs


def test_joint_limits_hold_under_random_calibrations(robot):
    """Random lines with zero offsets and directions changed among them (M206, M569, M501,
    M502), and after each change motors on and joint and Cartesian G0s, some out of range:
    every S_JOG goal, read back through the calibration it was sent under, is a joint angle
    within the joint's limits. (A hold's goal, the stop flag set, is where the servo is.)"""
    rng = random.Random(11)
    commands = [c for c in PROTOCOL["commands"] if c["code"] != "M2510"]
    clean_state(robot)
    robot.trace.poll()
    windows = [(robot.trace.events[-1]["cyc"], calibration(robot))]
    until = time.monotonic() + 90  # 30 calibrations (about 20 s here), or 90 s on a slow host
    while len(windows) <= 30 and time.monotonic() < until:
        r = rng.random()
        if r < 0.1:  # offsets and directions a user might set (random_line's are mostly refused)
            line = "M206 " + " ".join(f"{w}{rng.uniform(-40, 40):.1f}" for w in "ABCD" if rng.random() < 0.6)
        elif r < 0.15:
            line = "M569 " + " ".join(f"{w}{rng.choice((-1, 1))}" for w in "ABCD" if rng.random() < 0.6)
        else:
            line = random_line(rng, commands)
        r = robot.cmd(line, timeout_s=30)
        assert r.final is not None, line
        if r.ok and line.split()[0] in ("M206", "M569", "M501", "M502"):
            robot.cmd("M400", timeout_s=60)  # nothing sent under the old one comes after
            robot.trace.poll()
            windows.append((robot.trace.events[-1]["cyc"], calibration(robot)))
            robot.cmd("M17")  # the change turned the motors off
            for _ in range(4):
                words = " ".join(f"{w}{rng.uniform(-100, 100):.1f}" for w in "ABCD" if rng.random() < 0.8)
                robot.cmd(f"G0 {words} F18000", timeout_s=30)  # F: a random line's may be slow
                robot.cmd(f"G0 X{rng.uniform(-350, 350):.1f} Y{rng.uniform(-350, 350):.1f}", timeout_s=30)
        elif not r.ok and rng.random() < 0.3:
            robot.cmd("M999")
    robot.cmd("M400", timeout_s=60)
    robot.trace.poll()
    checked = recalibrated = 0
    for k, (since, (zero, dirs)) in enumerate(windows):
        until_cyc = windows[k + 1][0] if k + 1 < len(windows) else float("inf")
        events = [e for e in robot.trace.events if since <= e.get("cyc", -1) < until_cyc]
        joints = assert_jog_goals_within_limits(events, zero, dirs, skip_bits=0x21)
        checked += len(joints)
        recalibrated += sum(zero[j] != 0 or dirs[j] != 1 for j in joints)
    print(f"calibration soak: {len(windows)} calibrations, {checked} goals checked, "
          f"{recalibrated} of them under a changed one")
    assert len(windows) > 15 and recalibrated > 20, (len(windows), recalibrated)
    clean_state(robot)
