"""The line grammar on the wire: checksums, numbered lines, and sorting what the robot says."""
from dataclasses import dataclass, field
import re

_ERROR_RE = re.compile(r"^error:(-?\d+)(?:\s+(.*))?$")
_RESEND_RE = re.compile(r"^resend:(\d+)(?:\s+(.*))?$")


def checksum(text: str) -> int:
    """Marlin's checksum: the XOR of every byte before the `*`."""
    value = 0
    for byte in text.encode("ascii", "replace"):
        value ^= byte
    return value


def numbered(n: int, command: str) -> str:
    """`N<n> <command>*<xor>` as the kernel expects it (no line ending)."""
    body = f"N{n} {command}"
    return f"{body}*{checksum(body)}"


def parse_tokens(words) -> dict:
    """`KEY:VALUE` tokens into a dict of strings; words without a colon are kept under their own
    name with value None so a reader can still see them."""
    out = {}
    for word in words:
        key, sep, value = word.partition(":")
        if key:
            out[key] = value if sep else None
    return out


@dataclass
class Reply:
    """A final reply: `ok KEY:VALUE...` or `error:<code> [resend:<n>] <text>`."""
    ok: bool
    raw: str
    tokens: dict = field(default_factory=dict)
    code: int = 0
    text: str = ""
    resend: int = None
    data: list = field(default_factory=list)  # data lines that came before it

    @property
    def free_slots(self):
        return _int_or_none(self.tokens.get("Q"))


@dataclass
class Event:
    """An unsolicited `@<kind> KEY:VALUE ...` line."""
    kind: str
    tokens: dict
    raw: str

    @property
    def free_slots(self):
        return _int_or_none(self.tokens.get("Q"))


@dataclass
class Data:
    """Any other line: data before a final reply (M114, M115, M503...), or noise."""
    raw: str


def classify(line: str):
    """Sort one received line (without its line ending) into Reply, Event or Data."""
    if line == "ok" or line.startswith("ok "):
        return Reply(ok=True, raw=line, tokens=parse_tokens(line[2:].split()))
    if line.startswith("@"):
        kind, _, rest = line[1:].partition(" ")
        return Event(kind=kind, tokens=parse_tokens(rest.split()), raw=line)
    if line.startswith("error:"):
        match = _ERROR_RE.match(line)
        if not match:
            return Data(raw=line)  # `error:` with no number is no reply the grammar knows
        code, rest = int(match.group(1)), (match.group(2) or "")
        resend = None
        found = _RESEND_RE.match(rest)
        if found:
            resend, rest = int(found.group(1)), (found.group(2) or "")
        return Reply(ok=False, raw=line, code=code, text=rest.strip(), resend=resend)
    return Data(raw=line)


def _int_or_none(value):
    try:
        return int(float(value))
    except (TypeError, ValueError):
        return None
