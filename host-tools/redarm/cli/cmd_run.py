"""`redarm run PORT FILE.gcode`: check a whole file, then stream it with a progress bar."""
import sys

from tqdm import tqdm

from ..client.cliargs import add_port_options, open_arm
from ..client.errors import RobotError
from ..client.program import load_program
from ..client.table import Table
from ..client.verbs import check_mode_codes
from ..errors import InputError
from . import emit_json


def register(sub):
    p = sub.add_parser("run", help="stream a G-code file to the robot (checked whole first)",
                       description="Check every line of FILE against docs/protocol.json, then stream it, "
                                   "windowed by the free queue slots the robot reports, with numbered lines "
                                   "and resend. Stops at the first error and names its line (exit 2). "
                                   "Before the first move, the file also goes through the kernel's check "
                                   "mode (M2303: every target solved, nothing moves) unless --no-check. "
                                   "--dry-run checks only: against the table (no PORT needed), and with "
                                   "a PORT in the kernel's check mode too.")
    p.usage = "redarm run [options] PORT FILE\n       redarm run --dry-run [options] [PORT] FILE"
    p.add_argument("port", metavar="PORT", help="serial device, pty, or socket://HOST:PORT "
                   "(with --dry-run and no PORT: the file)")
    p.add_argument("file", metavar="FILE", nargs="?", help="the G-code file")
    add_port_options(p, port=False)
    p.add_argument("--dry-run", action="store_true",
                   help="check only (with PORT: also in the kernel's check mode); nothing moves")
    p.add_argument("--no-check", action="store_true",
                   help="skip the pass through the kernel's check mode before running")
    p.add_argument("--halt-on-error", action="store_true",
                   help="on an error, also stop the arm at once (`!`) instead of letting queued moves finish")
    p.add_argument("--no-wait", action="store_true", help="return after the last line is acknowledged "
                   "instead of waiting for the motion to end (M400)")
    p.add_argument("--json", action="store_true", help="print a JSON summary")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def run(args) -> int:
    if args.file is None:
        if not args.dry_run:
            raise InputError("give PORT and FILE (or --dry-run FILE to check a file without a robot)")
        args.port, path = None, args.port
    else:
        path = args.file
    table = Table.load(args.protocol)
    program = load_program(path, table)
    summary = {"file": path, "lines": program.total_lines, "commands": len(program)}
    args.protocol = table
    if args.dry_run and args.port:
        with open_arm(args) as arm:
            arm.check(program, source=path)
        summary["robot_checked"] = True
    if args.dry_run:
        summary.update(valid=True, protocol_version=table.version)
        if args.json:
            emit_json(summary)
        else:
            where = " and in the robot's check mode" if args.port else ""
            print(f"{path}: {len(program)} commands in {program.total_lines} lines, all valid "
                  f"(protocol {table.version}){where}")
        return 0
    bar = tqdm(total=len(program), unit="line", desc=path, disable=args.no_progress or args.json,
               file=sys.stderr, dynamic_ncols=True)
    try:
        with open_arm(args) as arm:
            try:
                if not args.no_check and check_mode_codes(table):
                    with tqdm(total=len(program), unit="line", desc=f"{path} (check)", leave=False,
                              disable=args.no_progress or args.json, file=sys.stderr,
                              dynamic_ncols=True) as check_bar:
                        arm.check(program, source=path, progress=check_bar)
                result = arm.stream(program, progress=bar, halt_on_error=args.halt_on_error, source=path)
                if not args.no_wait and table.has("M400"):
                    arm.wait()
            except KeyboardInterrupt:
                bar.close()
                arm.stop()
                print("redarm run: interrupted; the arm was told to stop (`!`)", file=sys.stderr)
                return 130
            except RobotError as exc:
                bar.close()
                if args.json:
                    emit_json(dict(summary, ok=False, error={"code": exc.code, "name": exc.name,
                                                             "text": exc.text, "file_line": exc.lineno,
                                                             "line": exc.line}))
                raise
    finally:
        bar.close()
    summary.update(ok=True, acked=result.acked, resends=result.resends, timeouts=result.timeouts,
                   elapsed_s=round(result.elapsed_s, 3),
                   lines_per_s=round(result.acked / result.elapsed_s, 1) if result.elapsed_s else None)
    if args.json:
        emit_json(summary)
    else:
        print(f"{path}: {result.acked} commands acknowledged in {result.elapsed_s:.2f} s"
              f" ({result.resends} resends, {result.timeouts} timeouts)")
    return 0
