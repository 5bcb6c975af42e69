#!/usr/bin/env python3
"""Generates the fixed-point kinematics tables (sine, arctangent, reciprocal, square root and
the default arm's two-link angles by |P2|^2) from config/arm.json into fx_tables.h."""
import json
import math
import sys
from pathlib import Path

from generated_file import write_or_check

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "config" / "arm.json"
DST = ROOT / "firmware" / "mega-kernel" / "src" / "kinematics" / "fx_tables.h"

POS_SCALE = 64  # positions in 1/64 mm (Q6): squares in Q12


def bam(rad: float) -> int:
    """Binary angle, 65536 per turn, as an unsigned 16-bit value."""
    return int(round(rad * 65536.0 / (2.0 * math.pi))) & 0xFFFF


def table(name: str, ctype: str, values, per_line: int = 12) -> list:
    out = [f"const {ctype} {name}[{len(values)}] RA_PROGMEM = {{"]
    for i in range(0, len(values), per_line):
        out.append("    " + ", ".join(str(v) for v in values[i:i + per_line]) + ",")
    out.append("};")
    return out


def render(arm: dict) -> str:
    l1, l2 = arm["link_mm"][0], arm["link_mm"][1]
    # sin over a quarter turn, Q15 (1.0 is 32767): 256 cells.
    sin_q15 = [min(32767, int(round(32768.0 * math.sin(i * math.pi / 512.0)))) for i in range(257)]
    # atan(t) for t in [0, 1], in quarter binary angles (pi/4 is 32768): 256 cells.
    atan_q = [min(65535, int(round(math.atan(i / 256.0) * 4.0 * 65536.0 / (2.0 * math.pi))))
              for i in range(257)]
    # 2^31 / x for x in [2^15, 2^16]: 256 cells of 128.
    recip = [min(65535, int(math.floor(2.0 ** 31 / (32768 + 128 * i)))) for i in range(257)]
    # sqrt(x) for x in [2^30, 2^32] by the top byte (64..256): 192 cells.
    sqrt_t = [min(65535, int(round(math.sqrt((64 + i) * 2.0 ** 24)))) for i in range(193)]
    # acos(k) for k in [-1, 1] in Q15, 512 cells of 128: for placing samples, not for answers.
    acos_t = [bam(math.acos(max(-1.0, min(1.0, (i * 128 - 32768) / 32768.0)))) for i in range(513)]
    # Two-link l1/l2 angles by |P2|^2 (Q12) across the annulus, in cells of 2^18 (64 mm^2):
    # theta2 >= 0 and the offset beta = atan2(l2 s2, l1 + l2 c2), theta1 = angle(P2) -+ beta.
    r2_lo = int(round((l1 - l2) ** 2 * POS_SCALE ** 2))
    r2_hi = int(round((l1 + l2) ** 2 * POS_SCALE ** 2))
    cells = (r2_hi - r2_lo + (1 << 18) - 1) >> 18
    t2, beta = [], []
    for i in range(cells + 1):
        r2 = (r2_lo + (i << 18)) / POS_SCALE ** 2
        c2 = max(-1.0, min(1.0, (r2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)))
        s2 = math.sqrt(max(0.0, 1.0 - c2 * c2))
        t2.append(bam(math.atan2(s2, c2)))
        beta.append(bam(math.atan2(l2 * s2, l1 + l2 * c2)))
    lines = [
        "// Fixed-point kinematics tables generated from config/arm.json by tools/gen_fx_tables.py:",
        "// do not edit. Read through board/pgm.h (flash on the AVR).",
        "#pragma once",
        "",
        "#include <stdint.h>",
        "",
        '#include "board/pgm.h"',
        "",
        "namespace redarm {",
        "namespace kin {",
        "namespace fx {",
        "",
        f"constexpr int32_t kPosScale = {POS_SCALE};",
        *table("kSinQ15", "uint16_t", sin_q15),
        *table("kAtanQuarterBam", "uint16_t", atan_q),
        *table("kRecip31", "uint16_t", recip),
        *table("kSqrtTop", "uint16_t", sqrt_t),
        *table("kAcosQ15", "uint16_t", acos_t),
        "",
        "// The default arm's two-link table (only valid for these l1 and l2).",
        f"constexpr float kTwoLinkL1Mm = {float(l1)!r}f;",
        f"constexpr float kTwoLinkL2Mm = {float(l2)!r}f;",
        f"constexpr int32_t kTwoLinkR2Lo = {r2_lo};",
        f"constexpr int32_t kTwoLinkR2Hi = {r2_hi};",
        f"constexpr int kTwoLinkCells = {cells};",
        *table("kTwoLinkTheta2", "uint16_t", t2),
        *table("kTwoLinkBeta", "uint16_t", beta),
        "",
        "}  // namespace fx",
        "}  // namespace kin",
        "}  // namespace redarm",
        "",
    ]
    return "\n".join(lines)


def main(argv):
    return write_or_check(ROOT, DST, render(json.loads(SRC.read_text())), argv)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
