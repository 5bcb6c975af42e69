"""`redarm term PORT`: an interactive terminal to the robot, with history, `?`/`!` and events set apart."""
import os
import signal
import sys
import time
from pathlib import Path

from ..client.cliargs import add_port_options, open_arm
from ..client.console import Console, setup_readline
from ..client.errors import CommandInvalid, ReplyTimeout, RobotError
from ..client.framing import Data, Event, Reply

HELP = """type G-code lines (checked against the kernel's table before sending; Tab completes codes)
  ? or Ctrl-\\  status line now (real-time byte)      ! or Ctrl-C  stop at once (real-time byte)
  /raw LINE  send LINE as it is, unchecked           /log           show every byte line sent and received
  /help      this text                               /quit or Ctrl-D  leave
replies: `ok` plain, `!! error` in red; events (@...) and lines nobody asked for: `<< `"""


def register(sub):
    p = sub.add_parser("term", help="interactive terminal to the robot (history, ?, !, events apart)",
                       description="An interactive terminal: each line is checked against the kernel's "
                                   "table, sent numbered, and its reply shown; `?` (or Ctrl-\\) asks for "
                                   "status and `!` (or Ctrl-C) stops the arm at once. Events print as they "
                                   "come, above the line being typed.")
    add_port_options(p)
    p.add_argument("--history", default=os.environ.get("REDARM_HISTORY", str(Path.home() / ".redarm_history")),
                   help="readline history file (default %(default)s)")
    p.add_argument("--no-color", action="store_true", help="no colours (prefixes only)")
    p.set_defaults(func=run)


def _kind_of_event(item):
    if isinstance(item, Event):
        return "fault" if item.kind in ("fault", "stop", "alarm", "error") else "event"
    if isinstance(item, Reply):
        return "ok" if item.ok else "error"
    return "event"


def readline_missing():
    from ..client import console as c
    return c.readline is None


def run(args) -> int:
    console = Console(colour=False if args.no_color else None)

    def on_event(item):
        raw = item.raw if isinstance(item, (Event, Reply, Data)) else str(item)
        console.show(_kind_of_event(item), raw)

    arm = open_arm(args, on_event=on_event)
    save_history = setup_readline(args.history, list(arm.table.commands), console) if console.interactive else (lambda: None)
    wire_log = []

    def log_wire(direction, text):
        if direction == "tx":
            console.show("sent", text)

    old_quit = None
    if console.interactive and hasattr(signal, "SIGQUIT"):
        # Ctrl-\ asks for the status at once (like BSD's Ctrl-T), even while the user types
        old_quit = signal.signal(signal.SIGQUIT, lambda *_: arm.link.realtime("?"))
    console.show("note", f"connected to {args.port} (protocol {arm.table.version}); /help for keys, Ctrl-D leaves")
    try:
        while True:
            try:
                console.at_prompt = not console.interactive or readline_missing()
                line = input(console.prompt if console.interactive else "")
            except EOFError:
                if not console.interactive:
                    time.sleep(0.3)  # piped input: let the last events arrive before leaving
                break
            except KeyboardInterrupt:
                arm.stop()
                console.at_prompt = False
                if console.interactive:
                    console.out.write("\n")
                console.show("note", "stop sent (`!`); Ctrl-D or /quit to leave")
                continue
            finally:
                console.at_prompt = False
            text = line.strip()
            if not text:
                continue
            if text in ("/quit", "/exit"):
                break
            if text == "/help":
                console.show("note", HELP)
                continue
            if text == "/log":
                if wire_log:
                    arm.link.raw_listeners.remove(wire_log.pop())
                    console.show("note", "wire log off")
                else:
                    wire_log.append(log_wire)
                    arm.link.raw_listeners.append(log_wire)
                    console.show("note", "wire log on (>> sent)")
                continue
            if text in ("?", "!"):
                arm.link.realtime(text)
                if text == "!":
                    console.show("note", "stop sent")
                continue
            if text.startswith("/raw "):
                arm.link.write_line(text[5:])
                continue
            try:
                reply = arm.send(text)
            except CommandInvalid as exc:
                console.show("error", f"not sent: {exc}")
                continue
            except RobotError as exc:
                console.show("error", f"error:{exc.code} {exc.name}: {exc.text}")
                continue
            except ReplyTimeout as exc:
                console.show("error", str(exc))
                continue
            except KeyboardInterrupt:
                arm.stop()
                console.show("note", "interrupted: stop sent (`!`)")
                continue
            for data in reply.data:
                console.show("data", data)
            console.show("ok", reply.raw)
    finally:
        if old_quit is not None:
            signal.signal(signal.SIGQUIT, old_quit)
        save_history()
        arm.close()
    if console.interactive:
        sys.stdout.write("\n")
    return 0
