"""Recovery and flow control against the fake kernel: lines and replies corrupted, glued, lost
or slow; windows by free slots; timeouts and keepalives. Each checks the fake ran every line
exactly once, in order."""
import random
import time

import pytest

import redarm.client as client
from redarm.client import ProtocolViolation, ReplyTimeout
from fakebot import MOVES, FakeRobot


@pytest.mark.parametrize("fault", ["corrupt_in", "merge_in", "drop_in", "drop_reply"])
def test_faults_on_the_wire_lose_nothing_and_double_nothing(table, fault):
    bot = FakeRobot(queue_slots=8)
    try:
        url = bot.serve_socket()
        with client.connect(url, protocol=table, timeout_s=0.15) as arm:
            rng = random.Random(fault)
            start = bot._rx_count
            hits = set(start + i for i in rng.sample(range(2, 110), 6))
            if fault == "drop_reply":
                hits = set(bot._reply_count + i for i in rng.sample(range(2, 110), 6))
            setattr(bot, fault, hits)
            acks = []
            result = arm.stream(MOVES, progress=lambda done, total: acks.append(done))
            assert bot.executed == MOVES, "every line run exactly once, in order"
            assert result.acked == len(MOVES) and acks[-1] == len(MOVES) == len(acks)
            if fault != "drop_reply":
                assert result.resends >= 1
            arm.send("M114")  # and the link is still in step afterwards
    finally:
        bot.close()


def test_heavy_corruption_still_exact(table):
    bot = FakeRobot(queue_slots=8)
    try:
        url = bot.serve_socket()
        with client.connect(url, protocol=table, timeout_s=0.3) as arm:
            rng = random.Random(7)
            bot.corrupt_in = {i for i in range(bot._rx_count, bot._rx_count + 400) if rng.random() < 0.1}
            result = arm.stream(MOVES)
        assert bot.executed == MOVES and result.resends > 5
    finally:
        bot.close()


def test_window_follows_free_slots(table):
    bot = FakeRobot(queue_slots=3, move_s=0.01)
    try:
        url = bot.serve_socket()
        with client.connect(url, protocol=table, timeout_s=1.0) as arm:
            result = arm.stream(MOVES[:40])
        assert result.acked == 40 and bot.executed == MOVES[:40]
        assert bot.blocked == 0, "the client never sent a move into a full queue"
    finally:
        bot.close()


def test_fixed_window_without_free_slot_reports(table):
    bot = FakeRobot(queue_slots=3, move_s=0.002, report_q=False)
    try:
        url = bot.serve_socket()
        with client.connect(url, protocol=table, timeout_s=1.0) as arm:
            result = arm.stream(MOVES[:40])
        assert result.acked == 40 and bot.executed == MOVES[:40]
    finally:
        bot.close()


def test_slow_replies(table):
    bot = FakeRobot()
    bot.reply_delay_s = 0.02
    try:
        url = bot.serve_socket()
        with client.connect(url, protocol=table, timeout_s=0.5) as arm:
            assert arm.stream(MOVES[:15]).acked == 15
        assert bot.executed == MOVES[:15]
    finally:
        bot.close()


def test_keepalive_extends_the_timeout(table):
    bot = FakeRobot(move_s=0.6)
    bot.busy_every_s = 0.05
    try:
        with client.connect(bot.serve_socket(), protocol=table, timeout_s=0.2, wait_timeout_s=0.2) as arm:
            arm.move_to(100, 0)
            arm.wait()  # 0.6 s with a 0.2 s timeout: kept alive by @busy
    finally:
        bot.close()


def test_wait_without_keepalive_times_out(table):
    bot = FakeRobot(move_s=4.0)  # far longer than 4 tries of 0.1 s plus their quiet drains
    try:
        with client.connect(bot.serve_socket(), protocol=table, timeout_s=0.1, wait_timeout_s=0.1) as arm:
            arm.move_to(100, 0)
            t0 = time.monotonic()
            with pytest.raises(ReplyTimeout, match="no reply to `M400` within 0.1 s"):
                arm.wait()
            assert time.monotonic() - t0 < 3.5
    finally:
        bot.close()


def test_robot_that_goes_silent(arm, bot):
    bot.silent = True
    arm.link.timeout_s = 0.1
    with pytest.raises(ReplyTimeout, match=r"no reply to `M114` within 0.1 s \(sent 4 times\)"):
        arm.send("M114")


def test_resend_of_a_line_never_sent_is_a_violation(arm, bot):
    bot.bogus_resend = 999
    with pytest.raises(ProtocolViolation, match="resend line 999"):
        arm.send("M114")


def test_kernel_counting_from_the_m110_number(table):
    bot = FakeRobot()
    bot.m110_next_is_n = True
    try:
        with client.connect(bot.serve_socket(), protocol=table, timeout_s=0.5) as arm:
            assert arm.stream(MOVES[:10]).acked == 10
            arm.send("M114")
        assert bot.executed == MOVES[:10] + ["M114"]
    finally:
        bot.close()


def test_replies_slower_than_the_timeout_change_nothing(table):
    bot = FakeRobot(queue_slots=8)
    try:
        with client.connect(bot.serve_socket(), protocol=table, timeout_s=0.1) as arm:
            bot.reply_delay_s = 0.15  # every reply comes after its line's timeout
            result = arm.stream(MOVES[:6])
        assert bot.executed == MOVES[:6] and result.acked == 6 and result.timeouts >= 1
    finally:
        bot.close()


def test_half_line_left_by_an_earlier_session(table):
    bot = FakeRobot()
    try:
        url = bot.serve_socket()
        bot._glue = "G0 X1"  # bytes of a line whose newline never came
        with client.connect(url, protocol=table, timeout_s=0.5) as arm:
            arm.stream(MOVES[:5])
        assert bot.executed == MOVES[:5]  # the glued line was refused, not run
    finally:
        bot.close()


def test_kernel_that_kept_its_own_count(table):
    bot = FakeRobot()
    bot.expected_n = 57
    bot.m110_ignored = True
    try:
        with client.connect(bot.serve_socket(), protocol=table, timeout_s=0.5) as arm:
            assert arm.stream(MOVES[:10]).acked == 10
            arm.send("M114")
        assert bot.executed == MOVES[:10] + ["M114"]
    finally:
        bot.close()
