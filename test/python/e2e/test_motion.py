"""Moves as the servo models see them: targets reached, G1 on its line, both ports at once."""
import math
import random
import threading

from .robot import COUNT_DEG, fk, joint_points


def joint_samples(robot, since_t):
    robot.trace.poll()
    return [(e["t_s"], [d for d in e["deg"]]) for e in robot.trace.of_kind("joints") if e["t_s"] >= since_t]


def test_joint_and_cartesian_moves_reach_their_targets(robot):
    robot.ok("M17")
    rng = random.Random(4)
    for _ in range(4):
        target = [rng.uniform(-60, 60) for _ in range(4)]
        robot.ok("G0 A%.2f B%.2f C%.2f D%.2f" % tuple(target))
        robot.wait_idle()
        ok, q = robot.wait_joints(target)
        assert ok, (q, target)
    for x, y in [(250, 0), (200, 120), (150, -100), (280, 60)]:
        robot.ok(f"G0 X{x} Y{y}")
        robot.wait_idle()
        # the servo's 0.325-degree counts over a 350 mm arm: about 1 mm at worst
        ok, xy = robot.wait_tool(x, y)
        assert ok, (x, y, xy)


def test_g1_keeps_the_tool_on_its_line(robot):
    robot.ok("M17")
    robot.ok("G0 X180 Y-60")
    robot.wait_idle()
    t0 = robot.sim.control("stats")["t_s"]
    robot.ok("G1 X260 Y80 F6000")
    robot.wait_idle()
    samples = joint_samples(robot, t0)
    assert len(samples) >= 10, "too few joint samples during the G1"
    (x0, y0), (x1, y1) = (180, -60), (260, 80)
    length = math.hypot(x1 - x0, y1 - y0)
    worst, worst_excess = 0.0, -1e9
    half_count = math.radians(COUNT_DEG / 2)
    for _, q in samples:
        x, y, _ = fk(q)
        off = abs((x - x0) * (y1 - y0) - (y - y0) * (x1 - x0)) / length
        # what the servos' 0.325-degree counts alone allow here: half a count at each joint,
        # times that joint's distance to the tool
        pts = joint_points(q)
        quant = half_count * sum(math.hypot(x - px, y - py) for px, py in pts[:3])
        worst = max(worst, off)
        worst_excess = max(worst_excess, off - quant)
    print(f"G1 worst distance from the line: {worst:.2f} mm, {worst_excess:+.2f} mm beyond what the "
          f"servo counts allow, over {len(samples)} samples")
    # measured on main's kernel: 0.7 to 2.0 mm beyond the counts, depending on when the
    # segments fall (docs/simulator.md); 2.5 mm is 0.7 % of the arm's reach
    assert worst_excess < 2.5, (worst, worst_excess)
    ok, xy = robot.wait_tool(x1, y1)
    assert ok, xy


def test_both_ports_at_once_replies_routed_right(robot):
    """USB and Wi-Fi each ask 30 FK queries at the same time; each gets its own answers."""
    results = {}

    def run(port, sign):
        got = []
        for i in range(30):
            a = sign * (i + 1)
            r = robot.cmd(f"M2302 A{a} B0 C0 D0", port=port)
            got.append((a, r))
        results[port] = got

    threads = [threading.Thread(target=run, args=("usb", 1)), threading.Thread(target=run, args=("wifi", -1))]
    for t in threads:
        t.start()
    for t in threads:
        t.join(120)
    for port, got in results.items():
        assert len(got) == 30
        for a, r in got:
            assert r.ok, (port, a, r)
            x, y, _ = fk([a, 0, 0, 0])
            t = r.tokens()
            assert abs(float(t["X"]) - x) < 0.05 and abs(float(t["Y"]) - y) < 0.05, (port, a, r)


def _jog_targets(robot, since_cyc, playtime=False):
    """The servo positions of each S_JOG the MCU sent after since_cyc (counts, per servo),
    each with its playtime (ticks of 11.2 ms) first when asked."""
    import sys
    from pathlib import Path
    sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "test" / "sim" / "bench"))
    import bus_trace
    raw = bytes(b for _, b in bus_trace.bus_tx_bytes(robot.trace.events, since_cyc))
    out = []
    for i, cmd in bus_trace.packets(raw):
        if cmd == 0x06 and i + raw[i + 2] <= len(raw):
            body = raw[i + 8:i + raw[i + 2]]  # playtime, then LSB, MSB, SET, ID per servo
            counts = [body[k] | ((body[k + 1] & 0x7F) << 8) for k in range(0, len(body), 4)]
            out.append((raw[i + 7], counts) if playtime else counts)
    return out


def test_a_g1_that_would_jump_to_another_configuration_is_refused_before_it_starts(robot):
    """From this RL pose (theta2 and theta3 near their limits) the line's psi runs out of the
    configuration part way: the nearest RL solution beyond is another configuration. The
    line used to go on through one S_JOG of 206 servo counts (67 degrees in 11 ms, the tool
    thrown off the line); then it stopped there with error 27 (@error, @stop) after 20 mm
    checks had passed it. Now the planner walks its path point by point first: error 27 is
    the G1's own reply, nothing moves, and the state stays holding (no M999 needed)."""
    robot.ok("M999")
    robot.ok("M17")
    robot.ok("G0 A-40.8153 B88.3780 C-84.7111 D0")
    robot.wait_idle()
    before = robot.joints()
    robot.trace.poll()
    start = robot.trace.events[-1]["cyc"]
    r = robot.cmd("G1 X279.9 Y153.83 F3000")
    assert r.code == 27 and not r.events, r
    robot.ok("M400")
    robot.trace.poll()
    assert _jog_targets(robot, start) == []  # no S_JOG since the G0's
    assert robot.status()["state"] == "holding"  # motors on, not stopped: no M999 needed
    assert max(abs(a - b) for a, b in zip(robot.joints(), before)) < 0.01


def test_a_g1_from_the_stretched_arm_keeps_the_joint_speed_limit(robot):
    """Near the stretched arm a short step of the tool turns theta2 fast: the first segments
    of this line asked for up to 25 servo counts in one 11.2 ms tick (725 deg/s against
    M203's 300) before the executor paced them; now every S_JOG's step per tick of its
    playtime is within the limit (10.3 counts, and one for the counts' rounding)."""
    robot.ok("M999")
    robot.ok("M17")
    paced_before = int(_m122(robot).get("segments_paced", 0))
    robot.trace.poll()
    start = robot.trace.events[-1]["cyc"]
    robot.ok("G0 A0 B0 C0 D0")  # its S_JOG (at least one) gives the counts the line starts from
    robot.wait_idle()
    robot.ok("G1 X200 Y120 F6000")
    robot.ok("M400", timeout_s=60)
    robot.trace.poll()
    jogs = _jog_targets(robot, start, playtime=True)
    prev, worst = jogs[0][1], 0.0
    for ticks, counts in jogs[1:]:
        worst = max(worst, max(abs(a - b) for a, b in zip(counts, prev)) / max(ticks, 1))
        prev = counts
    print(f"{len(jogs)} S_JOGs, fastest step {worst:.1f} counts per tick")
    limit = 300 * 0.0112 / COUNT_DEG  # counts per tick at 300 deg/s
    assert len(jogs) > 20 and worst <= limit + 1, (len(jogs), worst, limit)  # measured: 9.0
    paced = int(_m122(robot)["segments_paced"]) - paced_before
    assert paced > 0, paced  # measured: 2


def _m122(robot):
    return dict(w.split(":", 1) for w in " ".join(robot.ok("M122").data).split() if ":" in w)
