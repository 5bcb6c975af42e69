"""`redarm send/run/status` against the fake kernel: output, --json, exit codes, one-line errors."""
import json
import signal
import subprocess
import sys
import time


from redarm.cli import main
from fakebot import FIXTURE_TABLE

P = ["--protocol", str(FIXTURE_TABLE), "--timeout", "0.5", "--connect-timeout", "1"]


def test_send_prints_data_and_replies(url, bot, capsys):
    assert main(["send", url, "M114", "G0 X10 Y20", "?"] + P) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("X:200.00 Y:0.00") and out[1].startswith("ok")
    assert out[2].startswith("ok") and out[3].startswith("@status state:")
    assert bot.executed == ["M114", "G0 X10 Y20"]


def test_send_json(url, capsys):
    assert main(["send", url, "M115", "?", "--json"] + P) == 0
    doc = json.loads(capsys.readouterr().out)
    first, second = doc["replies"]
    assert first["ok"] and first["data"][0].startswith("FIRMWARE_NAME:redarm") and first["tokens"]["Q"] == "4"
    assert second["status"]["state"] == "idle" and second["status"]["free_slots"] == 4


def test_send_robot_error_is_one_line_exit_2(url, bot, capsys):
    bot.fail["G0"] = (12, "target unreachable")
    assert main(["send", url, "M17", "G0 X999 Y0", "M18"] + P) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["redarm send: robot error 12 unreachable: target unreachable (`G0 X999 Y0`)"]
    assert bot.executed == ["M17"]


def test_send_checks_every_line_before_connecting(url, bot, capsys):
    assert main(["send", url, "M17", "G0 Xfoo"] + P) == 2
    assert "argument:2: Xfoo: not a number" in capsys.readouterr().err
    time.sleep(0.05)
    assert bot.received == []


def test_status_text_and_json(url, capsys):
    assert main(["status", url] + P) == 0
    assert capsys.readouterr().out.startswith("idle ")
    assert main(["status", url, "--json"] + P) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["state"] == "idle" and doc["joints_deg"] == [0.0, 0.0, 0.0, 0.0] and doc["extra"] == "1"


def test_run_dry_run_without_a_port(tmp_path, capsys):
    f = tmp_path / "job.gcode"
    f.write_text("; a job\nG0 X200 Y0\nG1 X210 Y10 F20\nM400\n")
    assert main(["run", "--dry-run", str(f), "--json"] + P) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc == {"file": str(f), "lines": 4, "commands": 3, "valid": True, "protocol_version": 1}


def test_run_garbage_file_sends_nothing(tmp_path, url, bot, capsys):
    f = tmp_path / "junk.gcode"
    f.write_text("G0 X1 Y1\nG0 X2 Y2\nthis is not gcode\nG0 X3 Y3\n")
    assert main(["run", url, str(f)] + P) == 2
    err = capsys.readouterr().err.strip()
    assert err == f"redarm run: {f}:3: cannot read `is` as a G-code word in `this is not gcode` (nothing was sent)" \
        or err.startswith(f"redarm run: {f}:3:")
    assert len(err.splitlines()) == 1
    time.sleep(0.05)
    assert bot.received == []


def test_run_streams_and_summarises(tmp_path, url, bot, capsys):
    f = tmp_path / "job.gcode"
    lines = [f"G0 X{100 + i} Y{i}" for i in range(50)]
    f.write_text("\n".join(lines) + "\n")
    bot.corrupt_in = {60, 75}  # in the run itself (0-2 are M110, M2304, M2303; 3-52 the check pass)
    assert main(["run", url, str(f), "--json"] + P) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["ok"] and doc["acked"] == 50 and doc["resends"] >= 2
    assert bot.checked == lines and bot.executed == lines + ["M400"]


def test_run_finds_a_bad_target_before_anything_moves(tmp_path, url, bot, capsys):
    f = tmp_path / "job.gcode"
    f.write_text("M17\nG0 X1 Y1\n\nG1 X500 Y0\nG0 X2 Y2\n")
    bot.fail["G1"] = (12, "target unreachable")
    assert main(["run", url, str(f), "--no-progress"] + P) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1] == (f"redarm run: {f}:4: robot error 12 unreachable: target unreachable (`G1 X500 Y0`) "
                       "(found in the kernel's check mode: nothing moved)")
    assert bot.checked[0] == "G0 X1 Y1" and bot.executed == ["M17"] and not bot.check_mode


def test_run_without_check_stops_at_first_error_with_its_line(tmp_path, url, bot, capsys):
    f = tmp_path / "job.gcode"
    f.write_text("G0 X1 Y1\n\nG1 X500 Y0\nG0 X2 Y2\n")
    bot.fail["G1"] = (12, "target unreachable")
    assert main(["run", url, str(f), "--no-progress", "--no-check"] + P) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1] == f"redarm run: {f}:3: robot error 12 unreachable: target unreachable (`G1 X500 Y0`)"
    assert bot.executed[0] == "G0 X1 Y1" and "M400" not in bot.executed


def test_run_dry_run_on_the_robot_moves_nothing(tmp_path, url, bot, capsys):
    f = tmp_path / "job.gcode"
    f.write_text("G0 X1 Y1\nG1 X2 Y2\nM400\nM18\n")
    assert main(["run", "--dry-run", url, str(f), "--json"] + P) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["valid"] and doc["robot_checked"]
    assert bot.checked == ["G0 X1 Y1", "G1 X2 Y2"] and bot.executed == [] and not bot.check_mode


def test_missing_port_is_one_line(capsys):
    assert main(["status", "/dev/ttyNOPE7"] + P) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("redarm status: /dev/ttyNOPE7: no such port") and "\n" not in err


def _cli(*args, **kw):
    return subprocess.run([sys.executable, "-m", "redarm", *args], capture_output=True, text=True,
                          timeout=30, **kw)


def test_no_trace_when_the_robot_is_silent(bot, url):
    bot.silent = True
    r = _cli("send", url, "M114", *P)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert r.stderr.strip() == f"redarm send: {url}: no answer from a redarm kernel within 1 s"


def test_status_watch_until_interrupted(url):
    proc = subprocess.Popen([sys.executable, "-m", "redarm", "status", url, "--watch", "0.05", "--json", *P],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    first = "".join(proc.stdout.readline() for _ in range(3))  # three reports, however slow the machine
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=30)
    rows = [json.loads(line) for line in (first + out).splitlines()]
    assert proc.returncode == 0 and len(rows) >= 3 and all(r["state"] == "idle" for r in rows)
    assert "Traceback" not in err


def test_term_reads_piped_lines(url, bot):
    r = _cli("term", url, *P, "--no-color", input="M114\n?\nG77\n")
    assert r.returncode == 0, r.stderr
    out = r.stdout
    assert "X:200.00" in out and "<< @status state:idle" in out and "!! not sent: unknown command G77" in out
    assert bot.executed == ["M114"]


def test_ctrl_c_during_a_wait_stops_the_arm(bot, url):
    bot.move_s = 5.0
    proc = subprocess.Popen([sys.executable, "-m", "redarm", "send", url, "G0 X1 Y1", "M400", *P,
                             "--timeout", "10"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    end = time.monotonic() + 30
    while "M400" not in bot.executed and time.monotonic() < end:
        time.sleep(0.02)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=30)
    assert proc.returncode == 130 and "the arm was told to stop" in err and "Traceback" not in err
    end = time.monotonic() + 5
    while bot.state != "stopped" and time.monotonic() < end:  # the fake reads its socket in its own time
        time.sleep(0.02)
    assert bot.state == "stopped"


def test_wire_log(url, tmp_path, capsys):
    log = tmp_path / "wire.log"
    assert main(["send", url, "M114", "--log", str(log)] + P) == 0
    text = log.read_text().splitlines()
    assert text[0].startswith("# redarm wire log")
    assert any(l.split()[1:] == [">>", "M110", "N0"] for l in text)
    assert any(" << X:200.00" in l for l in text) and any(">> N" in l and "M114*" in l for l in text)
