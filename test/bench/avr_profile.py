"""Where solve_nearest_fast's cycles go on the ATmega2560: the kin bench's far-target calls.

Runs build/bench/avr_profile (a libsimavr program) on the AVR kin bench ELF and prints, per
function, its cycles per call inclusive of its callees and how often it is called; with
--flat, the cycles per function of the instructions themselves (LTO inlines most of the
search, so this is the view by code address); with --symbol NAME, that function's cycles by
64-byte stretch of its code, to read against `avr-objdump -d`.
"""
import argparse
import collections
import re
import subprocess
import sys

# The bench's far-target pass 0 makes the first 60 calls; a call that asks for a type check
# or ends in the float selector changes FastIkStats' counters and is left out (its own figure).
FIRST_CALL, LAST_CALL = 1, 60
ENTRY = "redarm::kin::solve_nearest_fast("
STATS = "fast_ik_statsEvE5stats"
STATS_SKIP = [(4, 4), (8, 4)]  # FastIkStats.fallbacks, .type_checks


def functions(elf):
    out = subprocess.run(["avr-nm", "-C", "-n", "-S", elf], capture_output=True, text=True,
                         check=True).stdout
    rows = []
    for line in out.splitlines():
        p = line.split(None, 3)
        if len(p) == 4 and p[2] in "tTwW":
            name = re.sub(r"\(anonymous namespace\)::", "", p[3])
            rows.append((int(p[0], 16), int(p[1], 16), re.sub(r"\(.*", "", name)))
    return rows


def data_symbol(elf, part):
    out = subprocess.run(["avr-nm", elf], capture_output=True, text=True, check=True).stdout
    for line in out.splitlines():
        if part in line:
            return int(line.split()[0], 16) & 0xFFFF
    sys.exit(f"avr_profile: no {part} in {elf}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tool", required=True)
    ap.add_argument("--elf", required=True)
    ap.add_argument("--flat", action="store_true")
    ap.add_argument("--symbol")
    ap.add_argument("--top", type=int, default=30)
    args = ap.parse_args()
    fns = functions(args.elf)
    entry = next(a for a, _, n in fns if n.startswith(ENTRY.rstrip("(")) and "fast" in n)
    stats = data_symbol(args.elf, STATS)
    syms_path = args.elf + ".fns"
    with open(syms_path, "w") as f:
        for a, _, n in fns:
            f.write(f"{a:x} {n}\n")
    flat_path = args.elf + ".flat"
    skips = [f"{stats + off:x}:{n}" for off, n in STATS_SKIP]
    res = subprocess.run([args.tool, args.elf, syms_path, hex(entry), str(FIRST_CALL), str(LAST_CALL),
                          flat_path] + skips, capture_output=True, text=True, check=True).stdout.splitlines()
    res = res[next(i for i, l in enumerate(res) if l.startswith("calls ")):]  # after simavr's own lines
    kept = int(res[0].split()[1])
    rows = sorted((tuple(l.split(" ", 2)) for l in res[1:]), key=lambda r: -float(r[0]))
    print(f"{kept} far-target calls of solve_nearest_fast (no type check, no fallback)")
    print(f"{'cycles/call':>12} {'calls/call':>10}  function (inclusive of its callees)")
    for cyc, n, name in rows[:args.top]:
        print(f"{float(cyc):12.0f} {float(n):10.2f}  {name}")
    flat = [(int(a, 16), int(c)) for a, c in (l.split() for l in open(flat_path))]
    starts = [(a, a + s, n) for a, s, n in fns]
    by_fn = collections.Counter()
    for a, c in flat:
        for lo, hi, n in starts:
            if lo <= a < hi:
                by_fn[n] += c
                break
    if args.flat:
        print(f"\n{'cycles/call':>12}  function (its own instructions; inlined callees included)")
        for n, c in by_fn.most_common(args.top):
            print(f"{c / kept:12.0f}  {n}")
    if args.symbol:
        lo, hi, n = next(s for s in starts if args.symbol in s[2])
        print(f"\n{n}: cycles/call by 64-byte stretch of its code ({lo:#x}..{hi:#x})")
        runs = collections.Counter()
        for a, c in flat:
            if lo <= a < hi:
                runs[(a - lo) // 64] += c
        for k in sorted(runs):
            print(f"  {lo + 64 * k:#07x} {runs[k] / kept:8.0f}")


if __name__ == "__main__":
    main()
