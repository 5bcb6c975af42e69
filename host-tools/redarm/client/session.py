"""Opening a session with the kernel: the port, the handshake, and proof that it is a redarm."""
import os
import re
import warnings

from .errors import NotResponding, RobotError
from .link import DEFAULT_TIMEOUT_S, DEFAULT_WAIT_TIMEOUT_S, Link
from .robot import Arm
from .table import Table
from .transport import DEFAULT_BAUD, Transport

BOOT_WAIT_S = 2.5  # a Mega resets when its USB port opens; its bootloader waits about 1.5 s
_USB_SERIAL_RE = re.compile(r"^/dev/(tty(ACM|USB)\d+|serial/.+|cu\..+)$|^COM\d+$")


def _check_identity(arm, port, on_warning):
    """M115 says FIRMWARE_NAME:redarm and the protocol version the kernel speaks."""
    if not arm.table.has("M115"):
        return
    info = arm.info()
    if info.name and info.name != "redarm":
        raise NotResponding(f"{port}: this is {info.name} firmware, not a redarm kernel")
    arm.kernel_info = info
    theirs = info.values.get("PROTOCOL_VERSION")
    ours = arm.table.version
    if theirs is not None and ours is not None and str(theirs) != str(ours):
        text = (f"{port}: the kernel speaks protocol {theirs} but {arm.table.source} is version "
                f"{ours}; lines are checked against the table's version")
        (on_warning or (lambda t: warnings.warn(t, stacklevel=3)))(text)


def _resets_on_open(port):
    """A real USB serial device (DTR resets the board); ptys and sockets do not."""
    try:
        real = os.path.realpath(port)
    except (OSError, ValueError):
        real = port
    return bool(_USB_SERIAL_RE.match(port) or _USB_SERIAL_RE.match(real))


def connect(port, baud=DEFAULT_BAUD, timeout_s=DEFAULT_TIMEOUT_S, protocol=None, numbered=True,
            connect_timeout_s=5.0, wait_timeout_s=DEFAULT_WAIT_TIMEOUT_S, on_event=None,
            advanced_ok=True, on_warning=None, wire_log=None):
    """Open `port` (a device, a pty, or `socket://host:port`), check that a redarm kernel answers,
    and return an `Arm`. `protocol` is a path to protocol.json or a `Table` (default: the repo's).
    With `advanced_ok` the kernel is asked (M2304 S1, when its table has it) to put its free
    queue slots and line number in every `ok`, which the streaming window follows. M115 then
    proves it is a redarm kernel; a protocol version other than the table's is reported through
    `on_warning(text)` (default: `warnings.warn`). `wire_log(direction, text)` sees every line
    sent ("tx") and received ("rx") from the start, handshake included."""
    table = protocol if isinstance(protocol, Table) else Table.load(protocol)
    transport = Transport(port, baud=baud)
    try:
        link = Link(transport, table, numbered=numbered, timeout_s=timeout_s, wait_timeout_s=wait_timeout_s,
                    raw_listeners=[wire_log] if wire_log else None)
        arm = Arm(link)
        if on_event:
            arm.on_event(on_event)
        reply = link.handshake(connect_timeout_s=connect_timeout_s,
                               boot_wait_s=BOOT_WAIT_S if _resets_on_open(port) else 0.0)
        if not reply.ok:
            raise RobotError(reply.code, table.error_name(reply.code),
                             reply.text or table.error_text(reply.code), line="M110 N0")
        if advanced_ok and table.has("M2304"):
            try:
                arm.send("M2304 S1")
            except RobotError:
                pass  # an older kernel: the window then follows `@status` polls only
        _check_identity(arm, port, on_warning)
        return arm
    except BaseException:
        transport.close()
        raise
