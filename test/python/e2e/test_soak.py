"""Random commands of the whole table on both command ports at once, against the real ELF."""
import random
import threading
import time

from .robot import ARM, COUNT_DEG, FINAL, PROTOCOL, jog_targets

# Calibration and IDs change what a joint's count means (and IDs make the servos silent):
# left out, so that every S_JOG goal can be checked against the joints' limits.
CALIBRATION = {"M206", "M569", "M2510"}
BAD_NUMBERS = ["nan", "inf", "-inf", "1e39", "-0", "", "1.2.3", "0x10", "+5", "99999999999"]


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
        while time.monotonic() < until:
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

    until = time.monotonic() + 20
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
    ids = [j["servo_id"] for j in ARM["joints"]]
    lo = [512 + j["min_deg"] / COUNT_DEG for j in ARM["joints"]]
    hi = [512 + j["max_deg"] / COUNT_DEG for j in ARM["joints"]]
    moved = 0
    for servo, goal, setbits in jogs:
        if servo in ids and not setbits & 0x20:  # a JOG-invalid tag moves nothing
            k = ids.index(servo)
            assert lo[k] - 1 <= goal <= hi[k] + 1, f"servo {servo} sent to count {goal}"
            moved += 1
    assert moved > 40, moved  # the random moves did move the arm
    for name in ("usb", "wifi"):
        port = robot.port(name)
        port.write(b"!")
        time.sleep(0.1)
        port.drain(0.3)
        robot.ok("M999", port=name)
        assert robot.ok("M115", port=name).data[0].startswith("FIRMWARE_NAME:redarm")
    robot.ok("M502")  # what the random lines set (speeds, FT90M pulses) is not the next test's
