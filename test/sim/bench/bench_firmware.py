#!/usr/bin/env python3
"""make bench-firmware: cycle-exact figures of the kernel ELF on the virtual robot.

Cycles of FK, IK and line parsing (bench markers in GPIOR0, or --profile on the ELF's symbols),
the latency from a G0 line's last byte to its S_JOG's first byte on the bus, the G1 segment
rate, the stream acceptance rate, free SRAM and the stack margin, and the simulator's own speed.
Writes JSON (--out) and prints a table."""
import argparse
import json
import re
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]
sys.path.insert(0, str(ROOT / "host-tools"))
sys.path.insert(0, str(ROOT / "test" / "python"))

from redarm.paths import FIRMWARE_ELF  # noqa: E402
from redarm.sim import SimProcess, TraceReader  # noqa: E402
from e2e.simlink import Port  # noqa: E402
from elf_symbols import function_at, static_ram, symbols  # noqa: E402
from bus_trace import (CPU_HZ, FRAME_S, bus_tx_bytes, line_end_cycle, packets,  # noqa: E402,F401
                       poll_in_flight, sjog_ends, sjog_times)

# What to time by entry/return when the kernel has no markers, found in `avr-nm -C`.
PROBES = {"fk": "redarm::kin::forward(", "ik": "redarm::kin::solve_nearest_fast(",
          "ik_enumeration": "redarm::kin::solve_sampled(", "parse_line": "redarm::proto::parse_line(",
          "dispatch_line": "redarm::app::dispatch_line("}
MARKERS = {1: "fk", 2: "ik", 3: "ik_enumeration", 4: "parse_line", 5: "dispatch_line"}


def wait_reply(port, timeout_s=30):
    line = port.read_until(lambda l: l.startswith("ok") or l.startswith("error:"), timeout_s)
    return line[-1] if line else None


def stream_run(port, trace, lines, window_bytes):
    """Stream lines; returns how many were answered ok and the accepted rate vs the line rate."""
    trace.poll()
    mark = len(trace.events)
    replies, pending, sent = [], [], 0
    deadline = time.monotonic() + 120
    if window_bytes is None:
        port.write(b"".join(lines))
        sent = len(lines)
    while len(replies) < len(lines) and time.monotonic() < deadline:
        while window_bytes and sent < len(lines) and sum(pending) + len(lines[sent]) <= window_bytes:
            port.write(lines[sent])
            pending.append(len(lines[sent]))
            sent += 1
        line = port.readline(3)
        if line is None:
            if window_bytes is None:
                break  # lines merged by an overflow never get a reply
            continue
        if line.startswith("ok") or line.startswith("error"):
            replies.append(line)
            if pending:
                pending.pop(0)
    trace.poll()
    ev = trace.events[mark:]
    rx = [e for e in ev if e["kind"] == "uart" and e["port"] == "usb" and e["dir"] == "rx"]
    tx = [e for e in ev if e["kind"] == "uart" and e["port"] == "usb" and e["dir"] == "tx"]
    ok = sum(1 for r in replies if r.startswith("ok"))
    out = {"lines": len(lines), "bytes_per_line": len(lines[0]), "ok": ok,
           "errors": sum(1 for r in replies if r.startswith("error")),
           "unanswered": len(lines) - len(replies)}
    if rx and tx:
        took = tx[-1]["t_s"] + len(tx[-1]["hex"]) // 2 * FRAME_S - rx[0]["t_s"]
        ideal = len(lines) * len(lines[0]) * FRAME_S
        out.update(took_s=took, ideal_s=ideal, accepted_fraction_of_line_rate=ok / len(lines) * ideal / took)
    return out


def joint_g0_latency(port, trace, samples=16):
    """Joint-space G0 from a holding arm that has been idle long enough for the idle status poll
    to run: newline's stop bit to the S_JOG's first byte. The idle times vary so the line ends
    at different phases of the poll."""
    lat, in_flight = [], 0
    for k in range(samples):
        line = "G0 A20 B-30 C10 D0" if k % 2 == 0 else "G0 A0 B0 C0 D0"
        time.sleep(0.12 + 0.037 * (k % 7))
        trace.poll()
        mark = len(trace.events)
        port.send(line)
        wait_reply(port)
        port.send("M400")
        wait_reply(port)
        trace.poll()
        ev = trace.events[mark:]
        done = line_end_cycle(ev)
        jogs = sjog_times(trace.events[max(0, mark - 400):], done)
        if jogs:
            lat.append((jogs[0] - done) / CPU_HZ)
            in_flight += poll_in_flight(trace.events[max(0, mark - 400):], done)
    if not lat:
        return None
    return {"min": min(lat) * 1e3, "max": max(lat) * 1e3, "mean": sum(lat) / len(lat) * 1e3,
            "n": len(lat), "poll_in_flight": in_flight}


def g1_periods(port, trace, lines, skip_first=False):
    """From X180 Y-80, the lines sent each on the last one's ok: the periods between S_JOGs
    (after the first one when skip_first: the line's planning comes before it)."""
    for line in ("G0 X180 Y-80", "M400"):
        port.send(line)
        wait_reply(port)
    trace.poll()
    start_cyc = trace.events[-1]["cyc"]
    for line in lines:
        port.send(line)
        wait_reply(port)
    port.send("M400")
    wait_reply(port, 60)
    trace.poll()
    jogs = sjog_times(trace.events, start_cyc)
    if len(jogs) < 3:
        return {"count": len(jogs)}
    k = 1 if skip_first else 0
    gaps = sorted((b - a) / CPU_HZ for a, b in zip(jogs[k:], jogs[k + 1:]))
    med = gaps[len(gaps) // 2]
    return {"count": len(jogs), "rate_hz": 1 / med, "median_period_ms": med * 1e3, "max_period_ms": gaps[-1] * 1e3}


def measure_speed(sim, port, busy, seconds=3.0):
    a = sim.control("stats")
    t_end = time.monotonic() + seconds
    n = 0
    while time.monotonic() < t_end:
        if busy:
            port.send("M2301 X210 Y95")
            wait_reply(port, 10)
            n += 1
        else:
            time.sleep(0.1)
    b = sim.control("stats")
    return {"sim_per_wall": (b["t_s"] - a["t_s"]) / (b["wall_s"] - a["wall_s"]),
            "sim_per_cpu": (b["t_s"] - a["t_s"]) / max(b["cpu_s"] - a["cpu_s"], 1e-9), "commands": n}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--elf", default=str(FIRMWARE_ELF))
    ap.add_argument("--out", default=str(ROOT / "build" / "bench" / "firmware.json"))
    args = ap.parse_args()
    elf = Path(args.elf)
    syms = symbols(elf)
    probes = {}
    for name, prefix in PROBES.items():
        hit = next((addr for s, (addr, kind) in syms.items() if s.startswith(prefix) and kind in "Tt"), None)
        if hit is not None:
            probes[name] = hit
    spec = ",".join(f"{n}=0x{a:x}" for n, a in probes.items())
    sim = SimProcess(elf=elf, fast=True, extra_args=["--profile", spec] if spec else [],
                     stderr=open(ROOT / "build" / "sim" / "bench-harness.log", "w"))
    trace = TraceReader(sim.trace_path)
    usb = Port(sim.usb)
    result = {"elf": str(elf), "probes": {n: hex(a) for n, a in probes.items()}}
    try:
        deadline = time.monotonic() + 5
        while time.monotonic() < deadline and not trace.of_kind("uart"):
            time.sleep(0.05)
        time.sleep(0.5)
        usb.drain(0.2)
        info = None
        usb.send("M115")
        for line in usb.read_until(lambda l: l.startswith("ok") or l.startswith("error"), 10) or []:
            if line.startswith("FIRMWARE_NAME:redarm"):
                info = line
        result["m115"] = info
        if info is None:
            # not the kernel yet (the placeholder ELF): say so, write why, and let make bench go on
            reason = f"{elf} does not answer M115 as the redarm kernel"
            out = Path(args.out)
            out.parent.mkdir(parents=True, exist_ok=True)
            out.write_text(json.dumps({"elf": str(elf), "skipped": reason}, indent=2) + "\n")
            print(f"bench-firmware: skipped: {reason}")
            return
        # line turnaround: last byte of a line in, first byte of its reply out (parse, dispatch,
        # reply): the proxy for parsing while parse_line is inlined away
        turn = {}
        for label, text in [("G90", "G90"), ("M114", "M114"),
                            ("numbered_with_comment", "N1 G90 ; a comment that makes the line longer")]:
            if text.startswith("N1"):
                usb.send("M110 N0")
                wait_reply(usb)
                cs = 0
                for ch in text.encode():
                    cs ^= ch
                text = f"{text}*{cs}"
            samples = []
            for _ in range(5):
                trace.poll()
                mark = len(trace.events)
                usb.send(text)
                wait_reply(usb)
                if text.startswith("N"):
                    usb.send("M110 N0")
                    wait_reply(usb)
                trace.poll()
                ev = trace.events[mark:]
                rx = [e for e in ev if e["kind"] == "uart" and e["port"] == "usb" and e["dir"] == "rx"]
                tx = [e for e in ev if e["kind"] == "uart" and e["port"] == "usb" and e["dir"] == "tx"]
                stream = [(e["cyc"] + round(i * FRAME_S * CPU_HZ), b) for e in rx
                          for i, b in enumerate(bytes.fromhex(e["hex"]))]
                nl = next(c for c, b in stream if b == 0x0A) + round(FRAME_S * CPU_HZ)
                first = next((e["cyc"] for e in tx if e["cyc"] >= nl), None)
                if first:
                    samples.append((first - nl) / CPU_HZ * 1e6)
            if samples:
                turn[label] = {"min_us": min(samples), "max_us": max(samples), "chars": len(text)}
        result["line_turnaround"] = turn
        # the computations, each a few times
        for _ in range(5):
            usb.send("M2302 A10 B-20 C30 D5")
            wait_reply(usb)
            usb.send("M2301 X210 Y95")
            wait_reply(usb)
        usb.send("M17")
        wait_reply(usb)
        usb.send("G0 A0 B0 C0 D0")
        wait_reply(usb)
        usb.send("M400")
        wait_reply(usb)
        # latency: a G0's last byte to its S_JOG's first byte
        lat, lat_end, g0_ik = [], [], []
        for k, (x, y) in enumerate([(250, 40), (200, 100), (260, -50), (180, 60), (230, 0)]):
            trace.poll()
            mark = len(trace.events)
            line = f"G0 X{x} Y{y}"
            usb.send(line)
            wait_reply(usb)
            usb.send("M400")
            wait_reply(usb)
            trace.poll()
            ev = trace.events[mark:]
            done = line_end_cycle(ev)  # the stop bit of the newline
            jogs = [c for c in sjog_times(ev, done)]
            if jogs:
                lat.append((jogs[0] - done) / CPU_HZ)
            # The IK of this G0 itself ("cycles ik" below averages every call, M2301's too).
            g0_ik += [e["cycles"] for e in ev if e["kind"] == "profile" and e["name"] == "ik"]
            ends = sjog_ends(ev, done)
            if ends:
                lat_end.append((ends[0] - done) / CPU_HZ)
        result["g0_to_sjog_ms"] = {"min": min(lat) * 1e3, "max": max(lat) * 1e3,
                                   "mean": sum(lat) / len(lat) * 1e3, "n": len(lat)} if lat else None
        result["g0_to_sjog_end_ms"] = {"min": min(lat_end) * 1e3, "max": max(lat_end) * 1e3,
                                       "mean": sum(lat_end) / len(lat_end) * 1e3,
                                       "n": len(lat_end)} if lat_end else None
        result["g0_ik_cycles"] = {"min": min(g0_ik), "max": max(g0_ik), "mean": sum(g0_ik) / len(g0_ik),
                                  "n": len(g0_ik)} if g0_ik else None
        result["g0_joint_to_sjog_ms"] = joint_g0_latency(usb, trace)
        # G1 segment rate on a long line, then from a host streaming ten short G1 lines (each
        # sent on the last one's ok): planned while the line before runs, started at its junction
        result["g1_segments"] = g1_periods(usb, trace, ["G1 X260 Y90 F3000"])
        result["g1_stream"] = g1_periods(usb, trace, [f"G1 X{180 + 8 * (i + 1)} Y{-80 + 15 * (i + 1)} F3000"
                                                      for i in range(10)], skip_first=True)
        # acceptance of a stream of short queued lines (check mode: validated, never moved),
        # sent all at once, then with GRBL-style character counting (at most 64 bytes unanswered)
        usb.send("M2303 S1")
        wait_reply(usb)
        lines = [b"G0 A%d B0 C0 D0\n" % (i % 60) for i in range(200)]
        result["stream_burst"] = stream_run(usb, trace, lines, window_bytes=None)
        result["stream_window64"] = stream_run(usb, trace, lines, window_bytes=64)
        usb.send("M2303 S0")
        wait_reply(usb)
        # simulator speed
        result["sim_speed_idle"] = measure_speed(sim, usb, busy=False)
        result["sim_speed_busy"] = measure_speed(sim, usb, busy=True)
        # The kernel's own count (M122: bytes above the heap its stack never painted over),
        # against the harness's low-water mark below.
        usb.send("M122")
        m122 = " ".join(usb.read_until(lambda l: l.startswith("ok") or l.startswith("error"), 10) or [])
        found = re.search(r"stack_margin:(\d+)", m122)
        result["stack_margin_m122_bytes"] = int(found.group(1)) if found else None
        stats = sim.control("stats")
        result["resets_during_bench"] = stats["resets"]
    finally:
        sim.stop()
    trace.poll()
    cyc = {}
    for e in trace.events:
        if e["kind"] == "profile":
            cyc.setdefault(e["name"], []).append(e["cycles"])
        elif e["kind"] == "mark":
            cyc.setdefault(MARKERS.get(e["id"], f"marker_{e['id']}"), []).append(e["cycles"])
    result["cycles"] = {n: {"min": min(v), "max": max(v), "mean": sum(v) / len(v), "calls": len(v)}
                        for n, v in cyc.items()}
    ram = static_ram(elf)
    heap_start = syms.get("__heap_start", syms.get("_end", (0, "")))[0] & 0xFFFF
    result["static_ram_bytes"] = ram
    result["min_sp"] = stats["min_sp"]
    result["stack_margin_bytes"] = stats["min_sp"] - heap_start if heap_start else None
    # Where the deepest stack was reached: the function then, and the calls open (innermost
    # first), each with the bytes of stack it held (from the SP after its call to the next's).
    if "min_sp_pc" in stats:
        chain = stats.get("min_sp_chain", [])
        names = function_at(elf, [stats["min_sp_pc"]] + [ret for ret, _ in chain])
        sps = [stats["min_sp"]] + [sp for _, sp in chain]
        result["min_sp_at"] = [{"function": names[i], "bytes": (sps[i + 1] - sps[i]) if i < len(chain) else None}
                               for i in range(len(names))]
    result["free_sram_bytes"] = 8192 - ram
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=2) + "\n")
    print_table(result)
    print(f"bench-firmware: wrote {out}")


def print_table(r):
    rows = []
    for name in ("fk", "ik", "ik_enumeration", "parse_line", "dispatch_line"):
        c = r["cycles"].get(name)
        rows.append((f"cycles {name}", f"{c['mean']:.0f} (min {c['min']}, max {c['max']}, {c['calls']} calls) = "
                     f"{c['mean'] / 16:.0f} us" if c else "not measured (inlined or never called)"))
    for name, c in r["cycles"].items():
        if name not in ("fk", "ik", "ik_enumeration", "parse_line", "dispatch_line"):
            rows.append((f"cycles {name}", f"{c['mean']:.0f} (min {c['min']}, max {c['max']})"))
    g = r.get("g0_to_sjog_ms")
    rows.append(("G0 last byte -> S_JOG first byte", f"{g['mean']:.3f} ms (min {g['min']:.3f}, max {g['max']:.3f})"
                 if g else "no S_JOG seen"))
    g = r.get("g0_ik_cycles")
    rows.append(("  of which the IK of those G0s", f"{g['mean']:.0f} cycles mean (min {g['min']}, max {g['max']}, "
                 f"{g['n']} calls) = {g['mean'] / 16000:.3f} ms" if g else "not measured"))
    g = r.get("g0_to_sjog_end_ms")
    rows.append(("G0 last byte -> S_JOG last byte", f"{g['mean']:.3f} ms (min {g['min']:.3f}, max {g['max']:.3f})"
                 if g else "no S_JOG seen"))
    g = r.get("g0_joint_to_sjog_ms")
    rows.append(("G0 joint-space last byte -> S_JOG", f"{g['mean']:.3f} ms (min {g['min']:.3f}, max {g['max']:.3f}, "
                 f"{g['n']} samples, {g['poll_in_flight']} with a poll in flight)" if g else "no S_JOG seen"))
    s = r.get("g1_segments", {})
    rows.append(("G1 segment rate", f"{s['rate_hz']:.1f} Hz (median {s['median_period_ms']:.2f} ms, max "
                 f"{s['max_period_ms']:.2f} ms, {s['count']} S_JOG)" if "rate_hz" in s else
                 f"{s.get('count', 0)} S_JOG seen"))
    s = r.get("g1_stream", {})
    rows.append(("G1 stream of 10 short lines", f"{s['rate_hz']:.1f} Hz (median {s['median_period_ms']:.2f} ms, max "
                 f"{s['max_period_ms']:.2f} ms, {s['count']} S_JOG)" if "rate_hz" in s else
                 f"{s.get('count', 0)} S_JOG seen"))
    for label, t in r.get("line_turnaround", {}).items():
        rows.append((f"line turnaround {label}", f"{t['min_us']:.0f} us (max {t['max_us']:.0f}), "
                     f"{t['chars']} chars, last byte in to first reply byte out"))
    for key, label in (("stream_burst", "all at once"),
                       ("stream_window64", "64-byte window (host round trips count)")):
        a = r.get(key)
        if a and "accepted_fraction_of_line_rate" in a:
            rows.append((f"stream acceptance, {label}",
                         f"{100 * a['accepted_fraction_of_line_rate']:.1f} % of the line rate ({a['ok']} of "
                         f"{a['lines']} lines of {a['bytes_per_line']} bytes ok, {a['errors']} errors, "
                         f"{a['unanswered']} unanswered)"))
        else:
            rows.append((f"stream acceptance, {label}", f"not measured ({a})"))
    rows.append(("static RAM", f"{r['static_ram_bytes']} of 8192 bytes"))
    rows.append(("stack low-water (min SP)", f"0x{r['min_sp']:04x}"))
    rows.append(("stack margin", f"{r['stack_margin_bytes']} bytes" if r["stack_margin_bytes"] is not None else "?"))
    rows.append(("stack margin, the kernel's paint count (M122)", f"{r.get('stack_margin_m122_bytes')} bytes"))
    if r.get("min_sp_at"):
        rows.append(("deepest stack in (callers after it)", " < ".join(
            f["function"].split("::")[-1] + (f" {f['bytes']} B" if f["bytes"] is not None else "")
            for f in r["min_sp_at"])))
    for k in ("sim_speed_idle", "sim_speed_busy"):
        v = r[k]
        rows.append((f"simulator speed, kernel {k.split('_')[-1]}",
                     f"{v['sim_per_wall']:.2f}x real time ({v['sim_per_cpu']:.2f}x per CPU second)"))
    if r.get("resets_during_bench"):
        rows.append(("WARNING", f"the kernel reset {r['resets_during_bench']} time(s) during the bench "
                     "(see build/sim/bench-harness.log)"))
    width = max(len(a) for a, _ in rows)
    print("firmware benchmark (cycle-exact on the virtual robot, 16 MHz)")
    for a, b in rows:
        print(f"  {a:<{width}}  {b}")


if __name__ == "__main__":
    main()
