"""`redarm term` driven as a person would: in tmux, keys typed with send-keys, screen read with capture-pane."""
import shutil
import subprocess
import sys
import time
import uuid

import pytest

from fakebot import FIXTURE_TABLE

pytestmark = pytest.mark.skipif(shutil.which("tmux") is None, reason="tmux not installed")


class Tmux:
    def __init__(self, command, width=140, height=40):
        self.sock = f"redarm-test-{uuid.uuid4().hex[:8]}"
        self._run("new-session", "-d", "-s", "t", "-x", str(width), "-y", str(height), command)

    def _run(self, *args):
        return subprocess.run(["tmux", "-L", self.sock, *args], capture_output=True, text=True, timeout=10)

    def keys(self, *keys):
        self._run("send-keys", "-t", "t", *keys)

    def screen(self):
        return self._run("capture-pane", "-p", "-t", "t").stdout

    def wait_for(self, text, timeout_s=30.0):  # generous: CI machines can be loaded
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            screen = self.screen()
            if text in screen:
                return screen
            time.sleep(0.05)
        raise AssertionError(f"{text!r} never appeared; screen:\n{self.screen()}")

    def alive(self):
        return self._run("has-session", "-t", "t").returncode == 0

    def kill(self):
        self._run("kill-server")


@pytest.fixture
def term(url, tmp_path):
    hist = tmp_path / "history"
    cmd = (f"{sys.executable} -m redarm term {url} --protocol {FIXTURE_TABLE} --timeout 0.5 "
           f"--history {hist} --no-color; sleep 30")
    t = Tmux(cmd)
    t.hist = hist
    yield t
    t.kill()


def test_term_session(term, bot):
    term.wait_for("connected to")
    term.keys("M114", "Enter")
    term.wait_for("X:200.00 Y:0.00")
    # The data line and its ok come as two writes: the screen can hold the first alone.
    term.wait_for("ok Q:4")
    term.keys("?", "Enter")
    term.wait_for("<< @status state:idle")
    term.keys("G0 X10 Y20", "Enter")
    term.keys("G77", "Enter")
    term.wait_for("!! not sent: unknown command G77")
    bot.fail["G1"] = (12, "target unreachable")
    term.keys("G1 X900 Y0", "Enter")
    term.wait_for("!! error:12 unreachable: target unreachable")
    bot.emit("@fault servo:3 overheat")
    term.wait_for("<< @fault servo:3 overheat")
    term.keys("C-c")
    term.wait_for("stop sent")
    time.sleep(0.1)
    assert bot.state == "stopped"
    term.keys("Up", "Up", "Enter")  # history: the line before the last (G77) again
    term.wait_for("unknown command G77")
    assert bot.executed[:2] == ["M114", "G0 X10 Y20"]
    term.keys("C-d")
    end = time.monotonic() + 15
    while time.monotonic() < end and "G0 X10 Y20" not in (term.hist.read_text() if term.hist.exists() else ""):
        time.sleep(0.05)
    assert "G0 X10 Y20" in term.hist.read_text()


def test_term_event_while_typing_keeps_the_line(term, bot):
    term.wait_for("connected to")
    term.keys("G0 X1")  # typed, not yet sent
    time.sleep(0.2)
    bot.emit("@note hello")
    screen = term.wait_for("<< @note hello")
    last = [l for l in screen.splitlines() if l.strip()][-1]
    assert last.startswith("redarm> G0 X1")
    term.keys("C-\\")  # status at once, the typed line kept
    screen = term.wait_for("<< @status state:idle")
    assert [l for l in screen.splitlines() if l.strip()][-1].startswith("redarm> G0 X1")
    term.keys(" Y2", "Enter")
    term.wait_for("ok")
    time.sleep(0.2)
    assert "G0 X1 Y2" in bot.executed
