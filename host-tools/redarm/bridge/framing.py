"""Frame rules of docs/websocket.md: which browser frames may become a Mega line, and how Mega bytes become frames."""
import json

REALTIME_ANYONE = ("!", "?")  # stop and status: accepted from every client, never held back
MEGA_LINE_CUT = 256  # bytes of one Mega line pushed to clients; the rest is dropped
FRAME_HARD_MAX = 4096  # bigger frames close the connection (1009)


class Rejected(Exception):
    """A frame that must not reach the Mega; code is one of docs/websocket.md section 3.3."""

    def __init__(self, code: str, text: str):
        super().__init__(text)
        self.code = code
        self.text = text


def is_control(frame: str) -> bool:
    return frame.startswith("{")


def parse_control(frame: str) -> dict:
    try:
        msg = json.loads(frame)
    except ValueError as exc:
        raise Rejected("bad_control", f"control message is not valid JSON: {exc}") from None
    if not isinstance(msg, dict) or not isinstance(msg.get("type"), str):
        raise Rejected("bad_control", "control message must be a JSON object with a string 'type'")
    return msg


def check_line(frame: str, line_max: int) -> str:
    """The protocol line a text frame carries (without newline), or Rejected. '' means ignore."""
    if frame.endswith("\r\n"):
        frame = frame[:-2]
    elif frame.endswith("\n"):
        frame = frame[:-1]
    if "\n" in frame or "\r" in frame:
        raise Rejected("multi_line", "one line per frame: a CR or LF inside the frame")
    for ch in frame:
        if not " " <= ch <= "~":
            raise Rejected("not_ascii", f"character {ch!r} is not printable ASCII")
    if len(frame) > line_max - 1:
        raise Rejected("too_long", f"line of {len(frame)} characters; the Mega takes at most {line_max - 1}")
    if not frame.strip():
        return ""
    return frame


def escape_mega_bytes(raw: bytes) -> str:
    """Printable ASCII as is, everything else as \\xNN, so noise stays readable and JSON-safe."""
    out = []
    for b in raw:
        if 0x20 <= b <= 0x7E and b != 0x5C:
            out.append(chr(b))
        elif b == 0x5C:
            out.append("\\\\")
        else:
            out.append(f"\\x{b:02X}")
    return "".join(out)


def line_frame(seq: int, line: str) -> str:
    return f"{seq} {line}"


def control(type_: str, **fields) -> str:
    return json.dumps({"type": type_, **fields}, separators=(",", ":"))


class LineAssembler:
    """Mega bytes to complete lines: CR before LF dropped, lines cut at MEGA_LINE_CUT bytes.

    feed() returns (lines, cut_count, noise_bytes): noise counts bytes that are not printable
    text, for the link's `noisy` state.
    """

    def __init__(self, cut: int = MEGA_LINE_CUT):
        self.cut = cut
        self.buf = bytearray()
        self.discarding = False

    def feed(self, data: bytes):
        lines, cuts, noise = [], 0, 0
        for b in data:
            if b == 0x0A:
                if not self.discarding:
                    if self.buf.endswith(b"\r"):
                        del self.buf[-1]
                    lines.append(escape_mega_bytes(bytes(self.buf)))
                self.buf.clear()
                self.discarding = False
                continue
            if not (0x20 <= b <= 0x7E or b in (0x0D, 0x09)):
                noise += 1
            if self.discarding:
                continue
            self.buf.append(b)
            if len(self.buf) >= self.cut:
                lines.append(escape_mega_bytes(bytes(self.buf)))
                self.buf.clear()
                self.discarding = True
                cuts += 1
        return lines, cuts, noise
