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
