"""Stored sequences on the virtual robot: counting a big log, check mode, M2410's L, the log header."""
import struct
import time

from .robot import booted

HEADER, POINTS, CAPACITY = 128, 136, 495


def crc16(data):
    """CRC-16/CCITT (0xFFFF start), as settings::crc16."""
    crc = 0xFFFF
    for b in data:
        crc ^= b << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) & 0xFFFF if crc & 0x8000 else (crc << 1) & 0xFFFF
    return crc


def point(seq):
    """An 8-byte point of sequence `seq`: every joint at its range's middle (angle 0), Z and
    gripper mid-range, G0. The sequence is bits 59..61 (the last byte's bits 3..5)."""
    bits = sum(1023 << (11 * j) for j in range(4)) | 128 << 44 | 64 << 52 | (seq & 7) << 59
    return bits.to_bytes(8, "little")


def log_image(seqs):
    """A 4 KB EEPROM image: blank settings, a valid sequence log of one point per entry."""
    image = bytearray(b"\xff" * 4096)
    head = struct.pack("<HH", 0x5153, len(seqs))
    image[HEADER:HEADER + 6] = head + struct.pack("<H", crc16(head))
    for i, s in enumerate(seqs):
        image[POINTS + 8 * i:POINTS + 8 * i + 8] = point(s)
    return image


def summary(reply):
    """M2411's data lines as {sequence: points}, and the store line's used and free."""
    counts = {int(reply.tokens(l)["S"]): int(reply.tokens(l)["points"])
              for l in reply.data if l.startswith("seq ")}
    store = [reply.tokens(l) for l in reply.data if l.startswith("store ")]
    return counts, int(store[0]["used"]), int(store[0]["free"])


def boot_text(robot):
    """Everything the kernel sent since boot, once a reply shows the banner's lines are out."""
    robot.ok("M115")
    return robot.tx_text("usb")


def test_the_summary_of_300_points_needs_no_float_decode(robot):
    """The brief's case: 300 x M2410 S0, then M2411. Each of the 8 counts decoded every point
    (~0.5 ms of float maths each), so the summary ran past the 1 s watchdog and reset the Mega
    after `seq S:5`. Counting reads one tag byte a point now."""
    robot.ok("M17")
    robot.ok("M2413")
    last = robot.ok_repeated("M2410 S0", 300)
    assert last.tokens()["points"] == "300", last
    resets = robot.reset_count()
    r = robot.cmd("M2411", timeout_s=5)
    counts, used, _ = summary(r)
    assert r.ok and counts == {0: 300, **{s: 0 for s in range(1, 8)}} and used == 300, r
    assert robot.reset_count() == resets
    robot.ok("M2413")


def test_a_full_log_lists_fast_and_one_sequence_skips_the_others(tmp_path):
    """495 points spread over the 8 sequences (the EEPROM image written here: no 495 round
    trips). Before: M2411 reset the Mega after `seq S:3` (~1.03 s simulated); now ~5 ms."""
    image = tmp_path / "eeprom.bin"
    image.write_bytes(log_image([i % 8 for i in range(CAPACITY)]))
    with booted(eeprom=image) as robot:
        assert "@warn sequences" not in boot_text(robot)  # a valid log: no warning
        robot.trace.poll()
        since = len(robot.trace.events)
        r = robot.cmd("M2411", timeout_s=5)
        assert r.ok and robot.reset_count() == 0, r
        took = robot.reply_seconds(since)
        counts, used, _ = summary(r)
        assert used == CAPACITY, r
        assert counts == {s: 62 if s < 7 else 61 for s in range(8)}, counts
        assert took < 0.1, f"M2411 took {took:.3f} s simulated"
        print(f"M2411 on a full log: {took * 1e3:.1f} ms simulated")
        r = robot.cmd("M2411 S7", timeout_s=10)  # next() skips 7 of every 8 entries unread
        points = [l for l in r.data if l.startswith("pt ")]
        assert r.ok and len(points) == 61 and points[-1].startswith("pt 60 "), r
        assert robot.cmd("M2410 S0").code == 20  # full: storage error


def test_check_mode_records_and_clears_nothing(robot):
    """M2303 S1 is a dry run: M2410 and M2413 check their words and reply as they would, but
    the EEPROM keeps what it had (before: M2410 appended the real pose, M2413 erased)."""
    robot.ok("M17")
    robot.ok("M2413")
    robot.ok("G0 A10 B10 C10 D0")
    robot.wait_idle()
    robot.ok("M2410 S2")
    free = summary(robot.ok("M2411"))[2]
    robot.ok("M2303 S1")
    try:
        robot.ok("G0 A-20 B5 C5 D0")
        r = robot.ok("M2410 S2 L1")
        assert r.tokens()["points"] == "2" and r.tokens()["free"] == str(free - 1), r
        assert robot.cmd("M2410 S2 L2").code == 10  # still validated
        assert robot.cmd("M2410 S9").code == 21
        robot.ok("M2413 S2")
        robot.ok("M2413")
        assert robot.cmd("M2413 S8").code == 21
    finally:
        robot.ok("M2303 S0")
    r = robot.ok("M2411 S2")
    points = [l for l in r.data if l.startswith("pt ")]
    assert len(points) == 1 and points[0].endswith("move:G0"), r
    assert abs(float(r.tokens(points[0])["A"]) - 10) < 0.2, points  # the real pose, kept
    robot.ok("M2413")


def test_m500_in_check_mode_writes_nothing(tmp_path):
    """M500 in a dry run (M2303 S1) used to store the settings; it is ok and writes nothing."""
    image = tmp_path / "eeprom.bin"
    with booted(eeprom=image) as robot:
        robot.ok("M203 A123 B200 C200 D200")
        robot.ok("M2303 S1")
        robot.ok("M500")
        robot.ok("M2303 S0")
    with booted(eeprom=image) as robot:
        assert "settings:blank" in boot_text(robot)
        assert not any("A123" in l for l in robot.ok("M503").data)


def test_m2410_takes_only_l0_or_l1(robot):
    """L is the G0/G1 flag: L2 and L-1 were stored (as G0); now error:10 and nothing stored."""
    robot.ok("M17")
    robot.ok("M2413 S3")
    for bad in ("L2", "L-1", "L0.5"):
        assert robot.cmd(f"M2410 S3 {bad}").code == 10, bad
    assert summary(robot.ok("M2411"))[0][3] == 0
    robot.ok("M2410 S3 L1")
    robot.ok("M2410 S3 L0")
    r = robot.ok("M2411 S3")
    assert [l.split()[-1] for l in r.data] == ["move:G1", "move:G0"], r
    robot.ok("M2413 S3")


def test_a_corrupt_log_header_warns_at_boot(tmp_path):
    """Two flipped header bytes used to empty every sequence silently. Now the boot says
    `@warn sequences:empty reason:crc`; an erased (never written) header says reason:blank;
    the header written at that boot is valid at the next, with no warning."""
    image = tmp_path / "eeprom.bin"
    data = log_image([1, 1, 2])
    data[HEADER] ^= 0xFF
    data[HEADER + 1] ^= 0xFF
    image.write_bytes(data)
    with booted(eeprom=image) as robot:
        assert "@warn sequences:empty reason:crc" in boot_text(robot)
        assert summary(robot.ok("M2411"))[1] == 0
    with booted(eeprom=image) as robot:
        assert "@warn sequences" not in boot_text(robot)
    with booted() as robot:  # no image: an erased EEPROM
        text = boot_text(robot)
        assert "@warn sequences:empty reason:blank" in text and "reason:crc" not in text, text
