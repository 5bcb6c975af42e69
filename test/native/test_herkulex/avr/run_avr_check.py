#!/usr/bin/env python3
"""make bench-herkulex: the driver on the AVR under the simulator with the servo models.

Runs hx_avr_check.elf (see hx_avr_check.cpp) on the harness with an overload injected, checks
what it reported on USB, and prints the cycles of the driver's entry points (--profile)."""
import json
import subprocess
import sys
import tempfile
from pathlib import Path

NS = "redarm::herkulex::Bus::"
PROBES = {"Bus::update": NS + "update(", "Bus::move": NS + "move(", "Bus::stop": NS + "stop(",
          "Bus::send_jog": NS + "send_jog(", "joint_to_count": NS + "joint_to_count(",
          "handle_packet": NS + "handle_packet("}


def main():
    elf, sim = sys.argv[1], sys.argv[2]
    nm = subprocess.run(["avr-nm", "-C", elf], capture_output=True, text=True, check=True).stdout
    spec = []
    for name, pat in PROBES.items():
        addr = next((l.split()[0] for l in nm.splitlines() if pat in l), None)
        if addr:
            spec.append(f"{name.replace('::', '_')}=0x{addr}")
    with tempfile.TemporaryDirectory() as d:
        trace = Path(d) / "trace.jsonl"
        r = subprocess.run([sim, elf, "--fast", "--stop-after", "2.5", "--trace", str(trace),
                            "--inject", "1.45 servo 2 overload", "--profile", ",".join(spec)],
                           capture_output=True, text=True, timeout=120)
        events = [json.loads(line) for line in trace.open()]
    usb = b"".join(bytes.fromhex(e["hex"]) for e in events
                   if e.get("kind") == "uart" and e.get("port") == "usb" and e.get("dir") == "tx")
    out = usb.decode(errors="replace").splitlines()
    print("\n".join("  " + l for l in out))
    want = ["begin ok", "init ok", "torque ok", "move ok", "fault 2 overload", "clear ok",
            "cleared ok", "torque_again ok", "done"]
    missing = [w for w in want if w not in out]
    pos = [l.split() for l in out if l.startswith("pos ")]
    bad_pos = [p for p, q in zip(pos, [30, -45, 60, -10])
               if abs(float(p[2]) - q) > 0.17 or p[3] != "1"]
    print("driver cycles on the ATmega2560 (16 MHz), from the simulator's profile:")
    for l in r.stderr.splitlines():
        if "profile" in l:
            print("  " + l.split("profile ", 1)[1])
    if missing or bad_pos or len(pos) != 4:
        print(f"bench-herkulex: FAILED (missing {missing}, positions {bad_pos or pos})",
              file=sys.stderr)
        print(r.stderr[-2000:], file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
