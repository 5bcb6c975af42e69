"""The client against the fake kernel: replies, events apart, numbering, resend, windows, timeouts."""
import threading
import time

import pytest

import redarm.client as client
from redarm.client import (NotResponding, PortDisconnected, PortError,
                           RobotError)
from fakebot import MOVES, FakeRobot



def test_basic_commands_over_a_socket(arm, bot):
    assert arm.info().name == "redarm"
    pose = arm.pose()
    assert (pose.x, pose.y, pose.z) == (200.0, 0.0, 30.0) and pose.type == "RR" and "Q" not in pose.extra
    assert pose.g == 50 and pose.measured_deg == (0.1, 0.1, 0.1, 0.1)
    st = arm.status()
    assert st.state == "idle" and st.free_slots == 4 and st.g == 50 and st.extra == {"extra": "1"}
    arm.motors_on()
    arm.move_to(150, 20, z=10, r=5, type="LR", speed=40)
    arm.move_joints(a=10, d=-5)
    arm.move_to(160, 20, linear=True)
    arm.gripper(30)
    arm.move_z(12.5)
    arm.wait()
    assert bot.executed[:1] == ["M114"]
    assert bot.executed[1:] == ["M17", "G0 X150 Y20 Z10 R5 F40 TLR", "G0 A10 D-5", "G1 X160 Y20",
                                "M280 P1 S30", "G0 Z12.5", "M400"]
    assert arm.pose().x == 160.0


def test_numbered_lines_start_after_m110(arm, bot):
    arm.send("M114")
    assert bot.received[0] == "M110 N0"
    assert bot.received[1].startswith("N1 M2304 S1*")  # Q: and N: in every ok, please
    assert bot.received[2].startswith("N2 M115*")  # is it a redarm kernel, which protocol?
    assert bot.received[3].startswith("N3 M114*")


def test_over_a_pty(table):
    bot = FakeRobot()
    try:
        path = bot.serve_pty()
        with client.connect(path, protocol=table, timeout_s=1.0) as arm:
            assert arm.pose().x == 200.0
            result = arm.stream(MOVES[:30])
        assert result.acked == 30 and bot.executed[1:] == MOVES[:30]
    finally:
        bot.close()


def test_events_never_mix_with_replies(arm, bot):
    seen = []
    arm.on_event(seen.append)
    bot.chatter = True  # an @status before every reply
    bot.data_before_ok = []
    result = arm.stream(MOVES[:20])
    assert result.acked == 20
    assert bot.executed[-20:] == MOVES[:20]
    assert len([e for e in seen if isinstance(e, client.Event) and e.kind == "status"]) >= 20
    bot.emit("@fault servo:2 overload")
    time.sleep(0.1)
    faults = [e for e in seen if isinstance(e, client.Event) and e.kind == "fault"]
    assert faults and faults[0].tokens == {"servo": "2", "overload": None}
    ev = arm.next_event(timeout_s=0.5)
    assert isinstance(ev, client.Event)


def test_unsolicited_lines_are_not_taken_as_data(arm, bot):
    seen = []
    arm.on_event(seen.append)
    bot.emit("stray boot chatter")
    time.sleep(0.1)
    reply = arm.send("M17")
    assert reply.data == [] and any(isinstance(e, client.Data) and e.raw == "stray boot chatter" for e in seen)


def test_data_lines_belong_to_their_reply(arm, bot):
    bot.data_before_ok = ["key:1", "key:2"]
    reply = arm.send("M17")
    assert reply.ok and reply.data == ["key:1", "key:2"]


def test_robot_error_carries_code_name_text(arm, bot):
    bot.fail["G1"] = (12, "target unreachable")
    with pytest.raises(RobotError) as info:
        arm.move_to(999, 0, linear=True)
    e = info.value
    assert (e.code, e.name, e.text, e.line) == (12, "unreachable", "target unreachable", "G1 X999 Y0")
    assert "robot error 12 unreachable" in str(e)
    arm.send("M114")  # still usable


def test_stream_stops_at_first_error_and_names_the_file_line(arm, bot):
    bot.fail["G1"] = (12, "target unreachable")
    lines = ["G0 X1 Y1", "; comment", "G0 X2 Y2", "G1 X3 Y3", "G0 X4 Y4"] + [f"G0 X{i} Y0" for i in range(20)]
    with pytest.raises(RobotError) as info:
        arm.stream(lines, source="job.gcode")
    assert info.value.lineno == 4 and str(info.value).startswith("job.gcode:4: robot error 12")
    sent_after = [c for c in bot.received if "G0 X4 Y4" in c]
    assert len(sent_after) <= 1  # at most what was already in flight


def test_halt_on_error_stops_the_arm(arm, bot):
    bot.fail["G1"] = (12, "target unreachable")
    with pytest.raises(RobotError):
        arm.stream(["G0 X1 Y1", "G1 X2 Y2", "G0 X3 Y3"], halt_on_error=True)
    time.sleep(0.05)
    assert bot.state == "stopped"


def test_invalid_stream_sends_nothing(arm, bot):
    before = list(bot.received)
    with pytest.raises(client.CommandInvalid, match="line 3"):
        arm.stream(["G0 X1 Y1", "G0 X2 Y2", "G77"])
    time.sleep(0.05)
    assert bot.received == before


def test_stop_and_reset(arm, bot):
    arm.stop()
    time.sleep(0.05)
    assert bot.state == "stopped"
    with pytest.raises(RobotError) as info:
        arm.move_to(100, 0)
    assert info.value.name == "stopped"
    arm.reset()
    arm.move_to(100, 0)


def test_silent_robot_at_connect(table):
    bot = FakeRobot()
    bot.silent = True
    try:
        t0 = time.monotonic()
        with pytest.raises(NotResponding, match="no answer from a redarm kernel within 0.5 s"):
            client.connect(bot.serve_socket(), protocol=table, connect_timeout_s=0.5)
        assert time.monotonic() - t0 < 3.0  # gives up at its timeout (generous for a loaded machine)
    finally:
        bot.close()


def test_babbling_port_is_named_at_connect(table):
    bot = FakeRobot()
    bot.silent = True
    try:
        url = bot.serve_socket()
        stop = threading.Event()

        def babble():
            while not stop.is_set():
                bot.emit("\x13\x7f garbage at the wrong baud")
                time.sleep(0.02)
        t = threading.Thread(target=babble, daemon=True)
        t.start()
        with pytest.raises(NotResponding, match="wrong baud"):
            client.connect(url, protocol=table, connect_timeout_s=0.4)
        stop.set()
    finally:
        bot.close()


def test_missing_port_and_refused_socket(table):
    with pytest.raises(PortError, match="no such port"):
        client.connect("/dev/ttyNOPE9", protocol=table)
    with pytest.raises(PortError, match="cannot open"):
        client.connect("socket://127.0.0.1:1", protocol=table)


def test_port_that_disconnects(arm, bot):
    bot.move_s = 0.05
    threading.Timer(0.1, bot.drop_connection).start()
    with pytest.raises(PortDisconnected):
        arm.stream(MOVES)
    with pytest.raises(PortDisconnected):
        arm.send("M114")


def test_plain_mode_without_numbers(table, bot, url):
    with client.connect(url, protocol=table, numbered=False, timeout_s=0.5) as arm:
        assert arm.stream(MOVES[:10]).acked == 10
    assert bot.received[:4] == ["M115", "M2304 S1", "M115", MOVES[0]]


def test_progress_callback_and_tqdm_like(arm):
    calls = []
    arm.stream(MOVES[:5], progress=lambda done, total: calls.append((done, total)))
    assert calls == [(i, 5) for i in range(1, 6)]

    class Bar:
        n = 0

        def update(self, k):
            self.n += k
    bar = Bar()
    arm.stream(MOVES[:7], progress=bar)
    assert bar.n == 7


def test_a_fault_during_a_stream_stops_it(table):
    bot = FakeRobot(queue_slots=4, move_s=0.02)
    try:
        with client.connect(bot.serve_socket(), protocol=table, timeout_s=1.0) as arm:
            threading.Timer(0.15, lambda: bot.emit("@fault servo:2 what:overload")).start()
            with pytest.raises(client.RobotHalted, match="servo fault while streaming: @fault servo:2"):
                arm.stream(MOVES, source="job.gcode")
            assert len(bot.executed) < len(MOVES)
    finally:
        bot.close()


def test_stop_from_another_thread_ends_a_stream(table):
    bot = FakeRobot(queue_slots=4, move_s=0.02)
    try:
        with client.connect(bot.serve_socket(), protocol=table, timeout_s=1.0) as arm:
            threading.Timer(0.15, arm.stop).start()
            with pytest.raises(client.RobotHalted, match="motion stopped while streaming"):
                arm.stream(MOVES)
            assert bot.state == "stopped" and len(bot.executed) < len(MOVES)
            arm.reset()
            arm.emergency_stop()  # a single M112 is no stream: its own @stop is expected
    finally:
        bot.close()


def test_other_firmware_is_named(table, bot, url):
    bot.reply_m115 = "FIRMWARE_NAME:Marlin 2.1 (Github)"
    with pytest.raises(NotResponding, match="this is Marlin firmware, not a redarm kernel"):
        client.connect(url, protocol=table, timeout_s=0.5)


def test_protocol_version_mismatch_is_a_warning(table, bot, url):
    bot.reply_m115 = "FIRMWARE_NAME:redarm PROTOCOL_VERSION:7"
    said = []
    with client.connect(url, protocol=table, timeout_s=0.5, on_warning=said.append) as arm:
        arm.send("M114")
    assert len(said) == 1 and "speaks protocol 7" in said[0]


def test_reachability_query(arm, bot):
    r = arm.reachable(200, 50, type="RR")
    assert r.reachable and r.types == ["RR", "LR"] and r.joints_deg == (10, 20, -30, 0) and r.type == "RR"
    assert bot.executed[-1] == "M2301 X200 Y50 TRR"
    no = arm.reachable(900, 0)
    assert not no.reachable and no.error == "unreachable"
    arm.home()
    assert bot.executed[-1] == "G28"


def test_a_failing_callback_does_not_kill_the_link(arm, bot, capfd):
    def broken(item):
        raise ValueError("oops")
    arm.on_event(broken)
    bot.emit("@note one")
    time.sleep(0.1)
    assert arm.pose().x == 200.0
    assert "event callback broken raised ValueError: oops" in capfd.readouterr().err


def test_a_port_in_use_is_named_busy(table):
    bot = FakeRobot()
    try:
        path = bot.serve_pty()
        with client.connect(path, protocol=table, timeout_s=0.5):
            with pytest.raises(PortError, match="busy: another program has it open"):
                client.connect(path, protocol=table, timeout_s=0.5)
    finally:
        bot.close()
