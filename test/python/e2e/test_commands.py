"""Every command of docs/protocol.json at least once on the real ELF (the table is loaded, and
a command without a case here fails the suite)."""
import pytest

from .robot import PROTOCOL, fk

TOL_DEG = 0.4  # the servo's 0.325-degree count, plus rounding


def near(a, b, tol):
    return abs(float(a) - float(b)) <= tol


def pos(robot):
    """M114's data line as a dict."""
    r = robot.ok("M114")
    line = next(l for l in r.data if "X:" in l)
    return dict(t.split(":", 1) for t in line.split() if ":" in t)


def pwm(robot, pin):
    robot.trace.poll()
    return [e for e in robot.trace.of_kind("pwm") if e["pin"] == pin]


def joints_at(robot, target, tol=TOL_DEG):
    return robot.wait_joints(target, tol)


def case_G0(robot):
    robot.ok("M17")
    robot.ok("G0 A10 B20 C-30 D5 F6000")
    robot.wait_idle()
    ok, q = joints_at(robot, [10, 20, -30, 5])
    assert ok, q
    robot.ok("G0 X200 Y80")
    robot.wait_idle()
    ok, xy = robot.wait_tool(200, 80)
    assert ok, xy


def case_G1(robot):
    robot.ok("M17")
    robot.ok("G0 X200 Y0")
    robot.ok("G1 X200 Y60 F3000")
    robot.wait_idle()
    ok, xy = robot.wait_tool(200, 60)
    assert ok, xy


def case_G4(robot):
    t0 = robot.sim.control("stats")["t_s"]
    robot.ok("G4 P200")
    robot.wait_idle()
    assert robot.sim.control("stats")["t_s"] - t0 >= 0.2


def case_G28(robot):
    robot.ok("M17")
    robot.ok("G0 A20 B-10 C10 D0")
    robot.ok("G28")
    robot.wait_idle()
    ok, q = joints_at(robot, [0, 0, 0, 0])
    assert ok, q


def case_G90(robot):
    robot.ok("G90")
    robot.ok("M17")
    robot.ok("G0 A12 B0 C0 D0")
    assert near(pos(robot)["A"], 12, 0.01)


def case_G91(robot):
    robot.ok("G90")
    robot.ok("M17")
    robot.ok("G0 A10 B0 C0 D0")
    robot.ok("G91")
    robot.ok("G0 A5")
    robot.ok("G0 A5")
    p = pos(robot)
    robot.ok("G90")
    assert near(p["A"], 20, 0.01), p


def case_M17(robot):
    robot.ok("M17")
    assert robot.status()["state"] in ("holding", "moving")


def case_M18(robot):
    robot.ok("M18")
    assert robot.status()["state"] == "idle"
    assert robot.cmd("G0 A1 B0 C0 D0").code == 18  # motors off
    robot.ok("M17")


def case_M110(robot):
    robot.ok("M110 N10")
    line = "N11 M114"
    cs = 0
    for ch in line.encode():
        cs ^= ch
    robot.ok(f"{line}*{cs}")
    bad = robot.cmd("N13 M114*0")
    assert bad.code in (5, 6) and "resend:12" in bad.final, bad
    # A damaged N with a good checksum: resent, not refused as an unknown command (error:1).
    for damaged in ("N-1 G4 P1", "Nx12 G4 P1", "G4 P1"):
        cs = 0
        for ch in damaged.encode():
            cs ^= ch
        r = robot.cmd(f"{damaged}*{cs}")
        assert r.code == 6 and "resend:12" in r.final, (damaged, r)


def case_M112(robot):
    robot.ok("M17")
    r = robot.cmd("M112")
    assert r.ok or r.code == 16, r
    assert robot.status()["state"] == "stopped"
    assert robot.cmd("G0 A1 B0 C0 D0").code == 16
    robot.ok("M999")


def case_M113(robot):
    robot.ok("M113 S1")
    robot.ok("M113 S2")


def case_M114(robot):
    p = pos(robot)
    for key in ("X", "Y", "Z", "R", "A", "B", "C", "D"):
        assert key in p, p
    assert "type" in p and p["type"] in ("RR", "RL", "LR", "LL")
    # R is the sum of the joints within one turn: an LL pose whose joints sum to -270.9 deg
    # shows R:89.07 (it showed -270.93), and G0 R takes either.
    robot.ok("M17")
    robot.ok("G0 A-82.66 B-89.96 C-8.31 D-90")
    robot.wait_idle()
    p = pos(robot)
    total = sum(float(p[k]) for k in "ABCD")
    assert -180.0 < float(p["R"]) <= 180.0 and abs(float(p["R"]) - (total + 360.0)) < 0.02, p
    # At half a turn R shows 180.00, never -180.00 (the range is (-180, 180]).
    robot.ok("G0 X200 Y0 R180 TRR")
    robot.wait_idle()
    assert pos(robot)["R"] == "180.00", pos(robot)
    assert robot.status()["R"] == "180.00"


def case_M115(robot):
    r = robot.ok("M115")
    assert r.data and r.data[0].startswith("FIRMWARE_NAME:redarm"), r


def case_M122(robot):
    r = robot.ok("M122")
    assert len(r.data) >= 2, r


def case_M154(robot):
    robot.ok("M154 S0.2")
    seen = robot.usb.read_until(lambda l: l.startswith("@status"), timeout_s=5)
    robot.ok("M154 S0")
    assert seen, "no periodic @status"


def case_M203(robot):
    robot.ok("M203 A200 B200 C200 D200")
    assert robot.cmd("M203 A-5").code == 10
    assert any(l.startswith("M203") and "A200" in l for l in robot.ok("M503").data)
    robot.ok("M502")  # back to the defaults


def case_M206(robot):
    robot.ok("M206 A0 B0 C0 D0")


def case_M220(robot):
    robot.ok("M220 S50")
    robot.ok("M220 S100")


def case_M280(robot):
    robot.ok("M17")
    robot.ok("M280 P0 S40")
    robot.wait_idle()
    robot.trace.wait_for(lambda e: e["kind"] == "pwm" and e["pin"] == "z" and e.get("z_mm") is not None
                         and abs(e["z_mm"] - 40) < 0.5, timeout_s=5)
    assert abs(pwm(robot, "z")[-1]["z_mm"] - 40) < 0.5, pwm(robot, "z")[-3:]


def case_M400(robot):
    robot.ok("M17")
    robot.ok("G0 A30 B0 C0 D0")
    robot.ok("M400")
    ok, q = joints_at(robot, [30, 0, 0, 0])
    assert ok, q  # M400 returned only once the servos were there


def case_M500(robot):
    robot.ok("M500")


def case_M501(robot):
    robot.ok("M501")


def case_M502(robot):
    robot.ok("M502")


def case_M503(robot):
    r = robot.ok("M503")
    assert r.data and all(l.split()[0][0] in "GM" for l in r.data if l.strip()), r


def case_M569(robot):
    robot.ok("M569 A1 B1 C1 D1")


def case_M999(robot):
    robot.ok("M999")


def case_M2232(robot):
    robot.ok("M17")
    robot.ok("M2232 V1")
    robot.wait_idle()
    robot.trace.wait_for(lambda e: e["kind"] == "pwm" and e["pin"] == "gripper" and e.get("open_pct", 99) < 1,
                         timeout_s=5)
    assert pwm(robot, "gripper")[-1]["open_pct"] < 1
    robot.ok("M2232 V0")


def case_M2300(robot):
    robot.ok("M2300 TKEEP")
    robot.ok("M2300")
    robot.ok("M2300 TANY")
    assert robot.cmd("M2300 TXX").code == 10


def case_M2301(robot):
    r = robot.ok("M2301 X200 Y100")
    t = r.tokens()
    assert t.get("reach") == "1", r
    far = robot.cmd("M2301 X900 Y0")
    assert far.code == 12 or far.tokens().get("reach") == "0", far


def case_M2302(robot):
    t = robot.ok("M2302 A0 B0 C0 D0").tokens()
    assert near(t["X"], 350, 0.05) and near(t["Y"], 0, 0.05), t
    t = robot.ok("M2302 A30 B-20 C10 D5").tokens()
    x, y, _ = fk([30, -20, 10, 5])
    assert near(t["X"], x, 0.05) and near(t["Y"], y, 0.05), (t, x, y)


def case_M2303(robot):
    robot.ok("M17")
    robot.ok("G0 A0 B0 C0 D0")
    robot.wait_idle()
    robot.ok("M2303 S1")
    robot.ok("G0 A45 B0 C0 D0")
    robot.ok("M2303 S0")
    robot.wait_idle()
    ok, q = joints_at(robot, [0, 0, 0, 0])
    assert ok, q  # a checked move never moves


def case_M2304(robot):
    r = robot.ok("M2304 S1")
    r2 = robot.ok("M114")
    robot.ok("M2304 S0")
    assert "Q" in r2.tokens(), r2


def case_M2410(robot):
    robot.ok("M17")
    robot.ok("M2413")
    robot.ok("G0 A10 B10 C10 D0")
    robot.ok("M2410 S0")
    robot.ok("G0 A-10 B-10 C-10 D0")
    robot.ok("M2410 S0")
    r = robot.ok("M2411 S0")
    assert len(r.data) >= 2, r


def case_M2411(robot):
    robot.ok("M2411")


def case_M2412(robot):
    robot.ok("M17")
    robot.ok("M2413")
    robot.ok("G0 A15 B5 C5 D0")
    robot.ok("M2410 S1")
    robot.ok("G0 A0 B0 C0 D0")
    robot.ok("M2412 S1")
    robot.wait_idle()
    ok, q = joints_at(robot, [15, 5, 5, 0], tol=0.5)
    assert ok, q


def case_M2413(robot):
    robot.ok("M2413")
    assert robot.cmd("M2412 S0").code == 21


def case_M2510(robot):
    robot.ok("M2510 A1 B2 C3 D4")
    assert robot.cmd("M2510 A1.5").code == 10  # IDs are whole numbers
    # A wrong ID faults the joint (no reply); M2510 still runs in the fault state, so the
    # right ID and M999 mend it (both were refused with error:17 and 19).
    r = robot.ok("M2510 A9")
    if not any(e.startswith("@fault") for e in r.events):
        assert robot.usb.read_until(lambda l: l.startswith("@fault"), 5.0), "no @fault"
    assert robot.status()["state"] == "fault"
    assert robot.cmd("M17").code == 17
    robot.ok("M2510 A1")
    robot.ok("M999")
    assert robot.status()["state"] != "fault"
    robot.ok("M17")


def case_M2520(robot):
    robot.ok("M2520 P0 L1000 H2000")
    r = robot.ok("M2520 P0")  # a query
    assert r.data and r.tokens(r.data[0]) == {"P": "0", "L": "1000", "H": "2000"}, r
    for bad in ("M2520 P0 L1500 H1500", "M2520 P1 L1000.5", "M2520 P0 H2600"):
        assert robot.cmd(bad).code == 10, bad
    assert robot.ok("M2520 P0").data[0] == r.data[0]  # unchanged


def case_M2700(robot):
    robot.ok("M2700 S2 C1", port="wifi")
    assert robot.trace.wait_for(lambda e: e["kind"] == "led" and e["led"] == "wifi" and e["on"], timeout_s=5)


CASES = {name[5:]: fn for name, fn in globals().items() if name.startswith("case_")}
TABLE = [c["code"] for c in PROTOCOL["commands"]]


def test_every_command_of_the_table_has_a_case():
    missing = [c for c in TABLE if c not in CASES]
    assert not missing, f"commands in docs/protocol.json without an e2e case: {missing}"
    stale = [c for c in CASES if c not in TABLE]
    assert not stale, f"e2e cases for commands no longer in the table: {stale}"


@pytest.mark.parametrize("code", TABLE)
def test_command(robot, code):
    if code not in CASES:
        pytest.fail(f"no e2e case for {code}")
    before = robot.reset_count()
    CASES[code](robot)
    assert robot.reset_count() == before, "the kernel reset during the case"
