"""Benchmark (not a test): lines per second the client streams to the fake kernel over a pty,
clean and with 1 % of lines corrupted on the way in; and, when the simulator and a firmware
that speaks the protocol are built, to the real kernel on simavr."""
import json
import os
import random
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from fakebot import FakeRobot  # noqa: E402

import redarm.client as client  # noqa: E402

TABLE = Path(__file__).resolve().parent / "protocol_fixture.json"
N = 2000


def run_fake(corrupt_rate):
    bot = FakeRobot(queue_slots=16)
    try:
        path = bot.serve_pty()
        with client.connect(path, protocol=client.Table.load(TABLE)) as arm:
            lines = [f"G0 X{150 + (i % 100)} Y{i % 50}" for i in range(N)]
            rng = random.Random(1)
            base = bot._rx_count
            bot.corrupt_in = {base + i for i in range(3 * N) if rng.random() < corrupt_rate}
            t0 = time.perf_counter()
            result = arm.stream(lines)
            dt = time.perf_counter() - t0
        assert bot.executed == lines, "lost or doubled lines"
        return {"lines": N, "seconds": round(dt, 3), "lines_per_s": round(N / dt), "resends": result.resends}
    finally:
        bot.close()


def run_sim(elf):
    """Lines through the real kernel, per simulated second (the harness's clock: what a real
    board would see) and per wall second: `G90` (nothing to compute: the link's and the
    client's rate) and Cartesian `G0` in check mode (solved on board, nothing moves)."""
    from redarm.sim import process as simproc
    if not simproc.HARNESS.exists() or not elf.exists() or b"FIRMWARE_NAME:redarm" not in elf.read_bytes():
        return None
    sim = simproc.SimProcess(elf=elf, fast=True, stderr=open(os.devnull, "w"))
    out = {}
    try:
        with client.connect(sim.usb, timeout_s=10, connect_timeout_s=20) as arm:
            arm.send("M2303 S1")
            for name, lines in (("G90", ["G90"] * 300),
                                ("G0_cartesian_check", [f"G0 X{200 + (i % 50)} Y{(i % 40) - 20}" for i in range(100)])):
                wire = sum(len(client.framing.numbered(1000 + i, l)) + 1 for i, l in enumerate(lines))
                t_sim0, t0 = sim.control("stats")["t_s"], time.perf_counter()
                result = arm.stream(lines)
                t_sim1, t1 = sim.control("stats")["t_s"], time.perf_counter()
                line_rate = 11520.0 / (wire / len(lines))  # lines/s a 115200-baud wire carries
                per_sim_s = len(lines) / (t_sim1 - t_sim0)
                out[name] = {"lines": len(lines), "lines_per_sim_s": round(per_sim_s),
                             "lines_per_wall_s": round(len(lines) / (t1 - t0)),
                             "wire_line_rate": round(line_rate),
                             "fraction_of_line_rate": round(per_sim_s / line_rate, 3), "resends": result.resends}
            arm.send("M2303 S0")
    finally:
        sim.stop()
    return out


def main():
    from redarm.paths import FIRMWARE_ELF
    out = {"fake_pty_clean": run_fake(0.0), "fake_pty_1pct_corrupt": run_fake(0.01)}
    sim = run_sim(Path(os.environ.get("REDARM_CLIENT_ELF", FIRMWARE_ELF)))
    for name, r in out.items():
        print(f"client streaming {name:24s} {r['lines_per_s']:7d} lines/s  ({r['lines']} lines in "
              f"{r['seconds']} s, {r['resends']} resends)")
    if sim:
        out["kernel_on_sim"] = sim
        for name, r in sim.items():
            print(f"client -> kernel on simavr, {name:20s} {r['lines_per_sim_s']:5d} lines per simulated s "
                  f"= {100 * r['fraction_of_line_rate']:.0f} % of the 115200-baud line rate "
                  f"({r['wire_line_rate']}/s); {r['lines_per_wall_s']} per wall s")
    else:
        print("client -> kernel on simavr: skipped (no harness, or the ELF is not the kernel yet)")
    print(json.dumps(out))


if __name__ == "__main__":
    main()
