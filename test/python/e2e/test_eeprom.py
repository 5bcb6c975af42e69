"""Settings saved with M500 survive a restart of the virtual robot (harness --eeprom)."""
from .robot import kernel_or_skip


def test_settings_survive_a_restart(tmp_path):
    image = tmp_path / "eeprom.bin"
    robot = kernel_or_skip(eeprom=image)
    try:
        robot.ok("M203 A123 B200 C200 D200")
        robot.ok("M500")
    finally:
        robot.close()
    assert image.stat().st_size == 4096
    robot = kernel_or_skip(eeprom=image)
    try:
        settings = robot.ok("M503").data
        assert any(l.startswith("M203") and "A123" in l for l in settings), settings
    finally:
        robot.close()
    robot = kernel_or_skip()  # without the image: defaults again
    try:
        assert not any("A123" in l for l in robot.ok("M503").data)
    finally:
        robot.close()
