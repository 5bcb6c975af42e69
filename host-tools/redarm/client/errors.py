"""The client's failures: one RedarmError subclass per way talking to the robot can go wrong."""
from ..errors import InputError, RedarmError


def _where(source, lineno) -> str:
    """The `FILE:LINE: ` (or `line N: `) prefix of a message about one line of a stream."""
    if source and lineno:
        return f"{source}:{lineno}: "
    return f"line {lineno}: " if lineno else ""


class PortError(RedarmError):
    """The port cannot be opened (missing device, refused socket, busy, no permission)."""


class PortDisconnected(PortError):
    """The port went away while in use (cable pulled, simulator ended, socket closed)."""


class ReplyTimeout(RedarmError):
    """No final reply to a line within its timeout, even after asking the robot again."""

    def __init__(self, message, line=None, timeout_s=None):
        super().__init__(message)
        self.line = line
        self.timeout_s = timeout_s


class NotResponding(ReplyTimeout):
    """Nothing a redarm kernel would say came back at connect (wrong port, baud, or firmware)."""


class RobotError(RedarmError):
    """The robot answered `error:<code> <text>` to a line."""

    def __init__(self, code, name, text, line=None, lineno=None, source=None):
        self.code = code
        self.name = name
        self.text = text
        self.line = line
        self.lineno = lineno
        self.source = source
        where = _where(source, lineno)
        what = f" (`{line}`)" if line else ""
        super().__init__(f"{where}robot error {code} {name}: {text}{what}")


class ProtocolViolation(RedarmError):
    """The robot said something the grammar does not allow (a reply nobody asked for, a resend
    of a line never sent, a line rejected again and again)."""


class CommandInvalid(InputError):
    """A line that the kernel's table (docs/protocol.json) rejects; nothing was sent."""

    def __init__(self, reason, line=None, lineno=None, source=None):
        self.reason = reason
        self.line = line
        self.lineno = lineno
        self.source = source
        where = _where(source, lineno)
        what = f" in `{line}`" if line else ""
        super().__init__(f"{where}{reason}{what}")


class TableError(RedarmError):
    """docs/protocol.json is missing or is not shaped as TEAM.md says."""


class RobotHalted(RobotError):
    """The kernel announced, while lines were streaming, that motion stopped on its own side:
    `@fault` (a servo fault), `@error` (a runtime error after a line was accepted), `@stop`
    (`!` or M112), or `@boot` (it reset). Nothing more was sent."""

    def __init__(self, event, line=None, lineno=None, source=None):
        self.event = event
        tokens = event.tokens
        code = tokens.get("code")
        try:
            code = int(code) if code is not None else None
        except ValueError:
            code = None
        text = tokens.get("text") or " ".join(f"{k}:{v}" if v is not None else k for k, v in tokens.items())
        super().__init__(code, event.kind, text or event.kind, line=line, lineno=lineno, source=source)
        where = f"{source}:{lineno}: " if source and lineno else ""
        what = {"boot": "the robot reset", "fault": "servo fault", "stop": "motion stopped",
                "error": "error during motion"}.get(event.kind, event.kind)
        self.args = (f"{where}{what} while streaming: {event.raw}",)
