"""What the port-using subcommands (term, send, run, status) share: options and opening the arm."""
import sys
import time

from ..errors import InputError
from .link import DEFAULT_TIMEOUT_S
from .session import connect
from .transport import DEFAULT_BAUD

PORT_HELP = "serial device, pty, or socket://HOST:PORT (e.g. /dev/ttyACM0, or the `usb` pty of `redarm sim`)"


def add_port_options(p, port=True):
    if port:
        p.add_argument("port", metavar="PORT", help=PORT_HELP)
    p.add_argument("--baud", type=int, default=DEFAULT_BAUD, help="baud rate (default %(default)s)")
    p.add_argument("--timeout", type=float, default=DEFAULT_TIMEOUT_S, metavar="S",
                   help="seconds to wait for each reply (default %(default)s; keepalives extend it)")
    p.add_argument("--connect-timeout", type=float, default=5.0, metavar="S",
                   help="seconds for the kernel to answer at connect (default %(default)s)")
    p.add_argument("--protocol", metavar="JSON", default=None,
                   help="the kernel's command table (default: docs/protocol.json)")
    p.add_argument("--plain", action="store_true",
                   help="send lines without numbers and checksums (no resend)")
    p.add_argument("--log", metavar="FILE", default=None,
                   help="append every line sent and received to FILE (seconds, >> or <<, the line)")


def open_arm(args, on_event=None):
    log = _open_log(getattr(args, "log", None))
    arm = connect(args.port, baud=args.baud, timeout_s=args.timeout, protocol=args.protocol,
                  numbered=not args.plain, connect_timeout_s=args.connect_timeout, on_event=on_event,
                  on_warning=lambda text: print(f"redarm: warning: {text}", file=sys.stderr),
                  wire_log=log)
    return arm


def _open_log(path):
    """A wire transcript: `<seconds since start> >>|<< <line>` per line, flushed as it goes."""
    if not path:
        return None
    try:
        fh = open(path, "a", encoding="ascii", errors="replace", buffering=1)
    except OSError as exc:
        raise InputError(f"{path}: cannot write the log: {exc.strerror or exc}") from None
    start = time.monotonic()
    fh.write(f"# redarm wire log {time.strftime('%Y-%m-%dT%H:%M:%S')}\n")

    def write(direction, text):
        fh.write(f"{time.monotonic() - start:10.4f} {'>>' if direction == 'tx' else '<<'} {text}\n")
    return write


def reply_dict(line, reply=None, error=None):
    """One line's outcome as JSON: the line, ok, KEY:VALUE tokens, data lines, or the error."""
    out = {"line": line, "ok": error is None and reply is not None and reply.ok}
    if reply is not None:
        out["tokens"] = {k: v for k, v in reply.tokens.items()}
        out["data"] = list(reply.data)
    if error is not None:
        out["error"] = {"code": getattr(error, "code", None), "name": getattr(error, "name", None),
                        "text": getattr(error, "text", str(error))}
    return out
