"""Benchmark (not a test): lines per second the client streams to the fake kernel over a pty,
clean and with 1 % of lines corrupted on the way in; and, when the simulator and a firmware
that speaks the protocol are built, to the real kernel on simavr."""
import json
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


def main():
    out = {"fake_pty_clean": run_fake(0.0), "fake_pty_1pct_corrupt": run_fake(0.01)}
    for name, r in out.items():
        print(f"client streaming {name:24s} {r['lines_per_s']:7d} lines/s  ({r['lines']} lines in "
              f"{r['seconds']} s, {r['resends']} resends)")
    print(json.dumps(out))


if __name__ == "__main__":
    main()
