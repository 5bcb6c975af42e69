#!/usr/bin/env python3
"""Generates the firmware's arm defaults header from config/arm.json (the one arm description)."""
import json
import math
import sys
from pathlib import Path

from generated_file import write_or_check

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "config" / "arm.json"
DST = ROOT / "firmware" / "mega-kernel" / "src" / "kinematics" / "arm_defaults.h"


def c_float(value) -> str:
    text = f"{float(value):.9g}"
    return (text if ("." in text or "e" in text) else text + ".0") + "f"


def render(arm: dict) -> str:
    def floats(values):
        return ", ".join(c_float(v) for v in values)

    joints = arm["joints"]
    rad = lambda key: [math.radians(j[key]) for j in joints]
    z, g = arm["z_axis"], arm["gripper"]
    lines = [
        "// Arm defaults generated from config/arm.json by tools/gen_arm_header.py: do not edit.",
        "#pragma once",
        "",
        "#define REDARM_ARM_LINK_MM {" + floats(arm["link_mm"]) + "}",
        f"#define REDARM_ARM_BASE_HEIGHT_MM {c_float(arm['base_height_mm'])}",
        "#define REDARM_ARM_MIN_RAD {" + floats(rad("min_deg")) + "}",
        "#define REDARM_ARM_MAX_RAD {" + floats(rad("max_deg")) + "}",
        "#define REDARM_ARM_MAX_SPEED_RAD_S {" + floats(rad("max_speed_deg_s")) + "}",
        "#define REDARM_ARM_ZERO_OFFSET_RAD {" + floats(rad("zero_offset_deg")) + "}",
        "#define REDARM_ARM_DIRECTION {" + ", ".join(str(int(j["direction"])) for j in joints) + "}",
        "#define REDARM_ARM_SERVO_ID {" + ", ".join(str(int(j["servo_id"])) for j in joints) + "}",
        f"#define REDARM_Z_MIN_MM {c_float(z['min_mm'])}",
        f"#define REDARM_Z_MAX_MM {c_float(z['max_mm'])}",
        f"#define REDARM_Z_PULSE_AT_MIN_US {int(z['pulse_at_min_us'])}",
        f"#define REDARM_Z_PULSE_AT_MAX_US {int(z['pulse_at_max_us'])}",
        f"#define REDARM_Z_HOME_MM {c_float(z['home_mm'])}",
        f"#define REDARM_GRIPPER_CLOSED_US {int(g['closed_us'])}",
        f"#define REDARM_GRIPPER_OPEN_US {int(g['open_us'])}",
        f"#define REDARM_GRIPPER_HOME_OPEN_PCT {c_float(g['home_open_pct'])}",
        "",
    ]
    return "\n".join(lines)


def main(argv):
    return write_or_check(ROOT, DST, render(json.loads(SRC.read_text())), argv)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
