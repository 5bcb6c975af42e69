"""A G-code file checked whole against the kernel's table before anything is sent."""
from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError
from .errors import CommandInvalid

MAX_FILE_BYTES = 64 * 1024 * 1024


@dataclass
class Program:
    source: str
    commands: list   # normalised lines, as they will be sent
    linenos: list    # the file line of each
    total_lines: int

    def __len__(self):
        return len(self.commands)


def load_program(path, table) -> Program:
    """Read and check every line; raise CommandInvalid naming the first bad line (and how many
    more there are) so that nothing is half-sent."""
    p = Path(path)
    try:
        if p.stat().st_size > MAX_FILE_BYTES:
            raise InputError(f"{path}: larger than {MAX_FILE_BYTES >> 20} MiB: is it G-code?")
        raw = p.read_bytes()
    except FileNotFoundError:
        raise InputError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise InputError(f"{path}: is a directory") from None
    except OSError as exc:
        raise InputError(f"{path}: cannot read: {exc.strerror or exc}") from None
    if b"\0" in raw[:4096]:
        raise InputError(f"{path}: binary data, not a G-code text file")
    text = raw.decode("ascii", "replace")
    return check_lines(text.splitlines(), table, source=str(path))


def check_lines(lines, table, source=None) -> Program:
    commands, linenos, bad = [], [], []
    count = 0
    for lineno, line in enumerate(lines, 1):
        count = lineno
        try:
            cmd = table.normalise(line, lineno=lineno, source=source)
        except CommandInvalid as exc:
            bad.append(exc)
            continue
        if cmd is not None:
            commands.append(cmd)
            linenos.append(lineno)
    if bad:
        first = bad[0]
        if len(bad) > 1:
            first.args = (f"{first.args[0]} (and {len(bad) - 1} more bad line{'s' if len(bad) > 2 else ''}; "
                          "nothing was sent)",)
        else:
            first.args = (f"{first.args[0]} (nothing was sent)",)
        first.bad_count = len(bad)
        first.all_errors = bad
        raise first
    return Program(source or "<lines>", commands, linenos, count)
