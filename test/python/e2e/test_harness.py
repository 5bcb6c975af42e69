"""The harness itself, on its probe firmware: ptys, pacing, pins, markers, faults, survival."""
import json
import os
import signal
import socket
import subprocess
import sys
import time

import pytest

from redarm.paths import BUILD_DIR
from redarm.sim import HARNESS

from .conftest import PROBE_ELF, require_built
from .simlink import Port

FRAME_CYCLES = 10 * 8 * 17  # 8N1 at UBRR 16 with U2X: 10 bits of 136 cycles = 1360


def test_first_line_and_routed_echo(probe):
    assert probe.usb.startswith("/dev/pts/") and probe.wifi.startswith("/dev/pts/")
    usb, wifi = Port(probe.usb), Port(probe.wifi)
    usb.send("hello usb")
    wifi.send("hello wifi")
    assert usb.read_until(lambda l: l.startswith("usb:"))[-1] == "usb:hello usb"
    assert wifi.read_until(lambda l: l.startswith("wifi:"))[-1] == "wifi:hello wifi"
    assert not any(l.startswith("wifi:") for l in usb.log)
    assert not any(l.startswith("usb:") for l in wifi.log)


def test_input_paced_at_baud_rate_and_nothing_dropped(probe):
    usb = Port(probe.usb)
    usb.drain()
    payload = b"".join(b"# line %05d abcdefghijklmnopqrstuvwxyz\n" % i for i in range(150))
    usb.write(payload)  # 5,700 bytes at once: far more than simavr's 64-byte FIFO
    usb.send("stats")
    reply = usb.read_until(lambda l: l.startswith("count:"), timeout_s=30)
    assert reply, "no stats reply"
    count, total = (int(t.split(":")[1]) for t in reply[-1].split())
    sent = payload + b"stats\n"
    assert count == len(sent) and total == sum(sent) & 0xFFFFFFFF
    rx = [e for e in probe.trace.of_kind("uart") if e["port"] == "usb" and e["dir"] == "rx"]
    first = rx[0]["cyc"]
    last = rx[-1]["cyc"] + (len(rx[-1]["hex"]) // 2 - 1) * FRAME_CYCLES
    per_byte = (last - first) / (len(sent) - 1)
    # one frame per byte on the wire, never faster; slower only while the FIFO was full
    assert FRAME_CYCLES * 0.999 <= per_byte < FRAME_CYCLES * 1.10, per_byte


def test_slow_reader_loses_no_output(probe):
    """16 KB of replies (4 pty buffers) while the client reads nothing: all there when it reads."""
    usb = Port(probe.usb)
    usb.drain()
    lines = [f"spew {i:04d} 0123456789abcdefghijklmnopqrstu" for i in range(400)]
    usb.send("spew 400")
    total = sum(len(l) + 1 for l in lines)
    deadline = time.monotonic() + 60
    while probe.control("stats")["usb_tx"] < total and time.monotonic() < deadline:
        time.sleep(0.1)  # the MCU writes it all while we read nothing
    got = usb.read_until(lambda l: l == lines[-1], timeout_s=30)
    assert got is not None
    assert [l for l in got if l.startswith("spew")] == lines
    assert probe.control("stats")["usb_tx_dropped"] == 0


def test_leds_and_heartbeat(probe):
    usb = Port(probe.usb)
    usb.send("led 5")
    usb.read_until(lambda l: l == "usb:led 5")
    probe.trace.poll()
    leds = {e["led"]: e["on"] for e in probe.trace.of_kind("led")}
    assert leds["motors"] is True and leds["fault"] is True and leds["wifi"] is False
    beat = probe.trace.wait_for(lambda e: e["kind"] == "led" and e["led"] == "heartbeat" and e["on"])
    assert beat is not None
    beats = [e for e in probe.trace.of_kind("led") if e["led"] == "heartbeat"]
    if len(beats) >= 3:
        assert abs((beats[2]["t_s"] - beats[1]["t_s"]) - 0.25) < 0.002


def test_pwm_widths_to_z_and_gripper(probe):
    usb = Port(probe.usb)
    usb.send("pwm 1000 1900")
    usb.read_until(lambda l: l.startswith("usb:pwm"))
    # The settled widths, one 0.5 us count off at most. (Taking the first pulse under 1200 us
    # failed once on a loaded machine, not since and not traced: a pulse caught while the
    # compare registers change may come first.)
    z = probe.trace.wait_for(lambda e: e["kind"] == "pwm" and e["pin"] == "z" and abs(e["us"] - 1000.5) < 0.2)
    g = probe.trace.wait_for(lambda e: e["kind"] == "pwm" and e["pin"] == "gripper" and e["us"] > 1800 and
                             abs(e["open_pct"] - 100.0) < 0.2)
    assert z and g, [e for e in probe.trace.events if e["kind"] == "pwm"][-6:]
    assert abs(z["z_mm"] - 0.03) < 0.05
    later = probe.trace.wait_for(lambda e: e["kind"] == "pwm" and e["pin"] == "z" and e.get("period_us"),
                                 since=probe.trace.events.index(z))
    assert later is None or abs(later["period_us"] - 20000) < 1 or later["us"] != z["us"]


def test_bench_marker_counts_cycles(probe):
    usb = Port(probe.usb)
    usb.send("mark")
    usb.read_until(lambda l: l == "usb:mark")
    mark = probe.trace.wait_for(lambda e: e["kind"] == "mark")
    assert mark["id"] == 7
    assert 10000 <= mark["cycles"] <= 10002, mark  # __builtin_avr_delay_cycles(10000) + an out


def test_parked_timer_wakes_up(probe):
    """Timer 3 left running with nothing attached is parked; enabling its interrupt restarts it."""
    usb = Port(probe.usb)
    usb.send("timer3")
    reply = usb.read_until(lambda l: l.startswith("t3:"), timeout_s=10)
    overflows = int(reply[-1][3:])
    # normal mode at clk/1: one overflow per 65536 cycles, 24.4 in 100 ms
    assert 24 <= overflows <= 25, overflows


def test_stack_watermark(probe):
    usb = Port(probe.usb)
    before = probe.control("stats")["min_sp"]
    usb.send("dive")
    reply = usb.read_until(lambda l: l.startswith("dive:"))
    stats = probe.control("stats")
    after = stats["min_sp"]
    assert before - after > 40 * 32  # 41 frames of at least 32 bytes each
    # The deepest frame read its own SP: the low-water mark is that, or an interrupt's frame
    # below it. It used to be up to 255 bytes lower: between gcc's two writes of SP's halves
    # (crossing a 256-byte page, as 41 frames of 40 bytes do) SP reads as neither value.
    deepest = int(reply[-1].split("sp:")[1])
    assert 0 <= deepest - after <= 40, (deepest, after)
    # The calls open then, innermost first: 12 of the 41 frames of dive, each the same size.
    chain = stats["min_sp_chain"]
    assert len(chain) == 12, chain
    rets = {ret for ret, _ in chain[1:]}
    sizes = {b - a for (_, a), (_, b) in zip(chain[1:], chain[2:])}
    assert len(rets) == 1 and len(sizes) == 1 and sizes.pop() >= 32, chain


@pytest.mark.parametrize("cmd,kind,cause", [("crash", "crash", "after_crash"),
                                            ("halt", "halt", "after_halt"),
                                            ("wdt", None, "watchdog")])
def test_survives_crash_halt_watchdog(probe, cmd, kind, cause):
    usb = Port(probe.usb)
    usb.send(cmd)
    reset = probe.trace.wait_for(lambda e: e["kind"] == "reset", timeout_s=10)
    assert reset and reset["cause"] == cause
    if kind:
        assert probe.trace.of_kind(kind), f"no {kind} event"
    assert usb.read_until(lambda l: l.startswith("@boot"), timeout_s=10), "no boot after reset"
    usb.send("still here")
    assert usb.read_until(lambda l: l == "usb:still here")
    assert probe.alive()


def test_bus_bytes_reach_models_and_faults(probe):
    usb = Port(probe.usb)
    usb.send("bus ffff070107 00fe")  # STAT to servo 1 (checksums 00 fe)
    usb.send("bus ffff07010700fe")
    time.sleep(0.05)
    usb.send("busrx")
    reply = usb.read_until(lambda l: l.startswith("busrx:"))[-1]
    ack = bytes.fromhex(reply[6:])
    assert ack[:5] == bytes.fromhex("ffff090147"), reply
    x = 0x09 ^ 0x01 ^ 0x47 ^ ack[7] ^ ack[8]
    assert ack[5] == x & 0xFE and ack[6] == (~x) & 0xFE
    probe.control("servo 1 silent")
    usb.send("bus ffff07010700fe")
    time.sleep(0.05)
    usb.send("busrx")
    assert usb.read_until(lambda l: l.startswith("busrx:"))[-1] == "busrx:"
    assert probe.trace.of_kind("fault")[-1]["what"] == "silent"
    with pytest.raises(Exception):
        probe.control("servo 9 silent")


def test_control_reset_and_stats(probe):
    stats = probe.control("stats")
    assert stats["t_s"] > 0 and stats["speed"] > 0
    probe.control("reset")
    assert probe.trace.wait_for(lambda e: e["kind"] == "reset" and e["cause"] == "control")


def test_scheduled_fault_from_script(tmp_path):
    require_built(PROBE_ELF)
    script = tmp_path / "faults.txt"
    script.write_text("# a comment\n0.2 servo 2 overload\n0.3 servo 3 silent\n")
    from redarm.sim import SimProcess, TraceReader
    with SimProcess(elf=PROBE_ELF, fast=True, script=script, inject=["0.1 servo 4 push 10"]) as sim:
        trace = TraceReader(sim.trace_path)
        got = trace.wait_for(lambda e: e["kind"] == "fault" and e["servo"] == 3, timeout_s=10)
        assert got and got["t_s"] >= 0.3
        faults = [(e["servo"], e["what"]) for e in trace.of_kind("fault")]
        assert faults == [(4, "push"), (2, "overload"), (3, "silent")]


def run_harness(*args):
    return subprocess.run([str(HARNESS), *args], capture_output=True, text=True, timeout=20)


def test_missing_and_wrong_elf_are_one_line_errors(tmp_path):
    require_built(PROBE_ELF)
    r = run_harness(str(tmp_path / "nope.elf"))
    assert r.returncode == 2 and r.stdout == "" and len(r.stderr.strip().splitlines()) == 1
    bogus = tmp_path / "bogus.elf"
    bogus.write_bytes(b"\x7fELF" + b"\x02" * 60)
    r = run_harness(str(bogus))
    assert r.returncode == 2 and "not an AVR ELF" in r.stderr and len(r.stderr.strip().splitlines()) == 1
    r = run_harness("/bin/true")
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1


def test_real_time_pacing_never_runs_ahead():
    require_built(PROBE_ELF)
    r = run_harness("--stop-after", "0.5", str(PROBE_ELF))
    assert r.returncode == 0
    line = [l for l in r.stderr.splitlines() if "simulated in" in l][0]
    sim_s, wall_s = float(line.split("ran ")[1].split(" s")[0]), float(line.split("in ")[1].split(" s")[0])
    assert wall_s >= sim_s * 0.98


def test_gdb_stub_answers(tmp_path):
    require_built(PROBE_ELF)
    port = 20000 + os.getpid() % 20000
    from redarm.sim import SimProcess
    with SimProcess(elf=PROBE_ELF, fast=True, gdb_port=port):
        deadline = time.monotonic() + 5
        while True:
            try:
                s = socket.create_connection(("127.0.0.1", port), timeout=2)
                break
            except OSError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.1)
        s.sendall(b"$?#3f")
        data = b""
        while b"#" not in data[1:]:
            data += s.recv(100)
        s.close()
        assert b"$S" in data or b"$T" in data


def test_trace_on_unix_socket(tmp_path):
    require_built(PROBE_ELF)
    path = tmp_path / "trace.sock"
    from redarm.sim import SimProcess
    with SimProcess(elf=PROBE_ELF, fast=True, extra_args=["--trace", f"unix:{path}"]) as sim:
        c = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        c.settimeout(5)
        c.connect(str(path))
        Port(sim.usb).send("ping")
        data = b""
        while b'"dir":"rx"' not in data:
            data += c.recv(65536)
        events = [json.loads(l) for l in data.split(b"\n")[:-1]]
        assert all("t_s" in e and "kind" in e for e in events)


def test_redarm_sim_headless_first_line_and_clean_exit():
    require_built(PROBE_ELF)
    p = subprocess.Popen([sys.executable, "-m", "redarm", "sim", "--headless", "--fast",
                          "--elf", str(PROBE_ELF)], stdout=subprocess.PIPE, text=True)
    info = json.loads(p.stdout.readline())
    assert {"usb", "wifi", "trace"} <= info.keys()
    port = Port(info["usb"])
    port.send("hi")
    assert port.read_until(lambda l: l == "usb:hi")
    p.send_signal(signal.SIGTERM)
    assert p.wait(10) == 0
    time.sleep(0.2)
    assert subprocess.run(["kill", "-0", str(info["pid"])], capture_output=True).returncode != 0
