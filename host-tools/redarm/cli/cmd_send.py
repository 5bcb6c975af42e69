"""`redarm send PORT LINE...`: send lines (each checked first), print the replies."""
import sys

from ..client.cliargs import add_port_options, open_arm, reply_dict
from ..client.errors import CommandInvalid, RobotError
from ..client.table import Table
from . import emit_json


def register(sub):
    p = sub.add_parser("send", help="send G-code lines to the robot and print the replies",
                       description="Send each LINE (checked against docs/protocol.json first; all are "
                                   "checked before the first is sent) and print its data lines and reply. "
                                   "`?` and `!` are sent as the real-time status and stop bytes. "
                                   "Stops at the first error (exit 2).")
    add_port_options(p)
    p.add_argument("lines", nargs="+", metavar="LINE", help="a command line such as 'G0 X200 Y0' or M114")
    p.add_argument("--json", action="store_true", help="print the replies as JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    table = Table.load(args.protocol)
    plan = []
    for i, line in enumerate(args.lines, 1):
        if line.strip() in table.realtime or line.strip() in ("?", "!"):
            plan.append(("rt", line.strip()))
            continue
        text = table.normalise(line, lineno=i, source="argument")
        if text is None:
            raise CommandInvalid("empty line", line=line, lineno=i, source="argument")
        plan.append(("line", text))
    args.protocol = table
    results = []
    with open_arm(args) as arm:
        for kind, text in plan:
            if kind == "rt" and text == "?":
                status = arm.status()
                results.append({"line": "?", "ok": True, "status": status.as_dict(), "raw": status.raw})
                if not args.json:
                    print(status.raw)
                continue
            if kind == "rt":
                arm.link.realtime(text)
                results.append({"line": text, "ok": True})
                continue
            try:
                reply = arm.send(text)
            except KeyboardInterrupt:
                arm.stop()  # Ctrl-C while a line waits (M400, a held move): the arm stops too
                print("redarm send: interrupted; the arm was told to stop (`!`)", file=sys.stderr)
                return 130
            except RobotError as exc:
                results.append(reply_dict(text, error=exc))
                if args.json:
                    emit_json({"port": args.port, "replies": results})
                raise
            results.append(reply_dict(text, reply))
            if not args.json:
                for data in reply.data:
                    print(data)
                print(reply.raw)
                sys.stdout.flush()
    if args.json:
        emit_json({"port": args.port, "replies": results})
    return 0
