"""Settings saved with M500 survive a restart of the virtual robot (harness --eeprom)."""
from .robot import booted


def test_settings_survive_a_restart(tmp_path):
    image = tmp_path / "eeprom.bin"
    with booted(eeprom=image) as robot:
        robot.ok("M203 A123 B200 C200 D200")
        robot.ok("M500")
    assert image.stat().st_size == 4096
    with booted(eeprom=image) as robot:
        settings = robot.ok("M503").data
        assert any(l.startswith("M203") and "A123" in l for l in settings), settings
    with booted() as robot:  # without the image: defaults again
        assert not any("A123" in l for l in robot.ok("M503").data)


def test_a_long_sequence_lists_whole_without_a_reset(robot):
    """M2411 S<n> of 300 points (18.6 KB of data lines, 1.6 s of wire at 115200): it prints a
    point a pass, when its line fits the transmit ring. Printed in one call, it waited on the
    ring past the 1 s watchdog: a 250-point list reset the Mega after 217 points, no `ok`."""
    robot.ok("M17")
    robot.ok("M2413 S3")
    robot.ok_repeated("M2410 S3", 300)
    resets = robot.reset_count()
    r = robot.cmd("M2411 S3", timeout_s=30)
    points = [line for line in r.data if line.startswith("pt ")]
    assert r.ok and len(points) == 300, (r.final, len(points))
    assert points[0].startswith("pt 0 ") and points[-1].startswith("pt 299 "), (points[0], points[-1])
    assert robot.reset_count() == resets
    robot.ok("M2413 S3")
