"""Both command ports at once, and a host that ignores flow control: what is lost, and said."""
import re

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
