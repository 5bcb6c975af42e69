"""Golden transcripts (golden/*.txt): a script of lines and the replies expected, run on the ELF."""
import fnmatch
from pathlib import Path

import pytest

from .robot import FINAL

GOLDEN = sorted((Path(__file__).parent / "golden").glob("*.txt"))


def checksum(text):
    cs = 0
    for ch in text.encode():
        cs ^= ch
    return cs


def parse(path):
    steps = []
    for raw in path.read_text().splitlines():
        if raw.startswith(">"):
            line = raw[2:]
            if line.endswith("*CS"):
                line = f"{line[:-3]}*{checksum(line[:-3])}"
            steps.append((line, []))
        elif raw.startswith("<"):
            steps[-1][1].append(raw[2:])
    return steps


def matches(got, expected):
    """Line by line fnmatch; a pattern `...` stands for any number of lines."""
    if not expected:
        return not got
    if expected[0] == "...":
        return any(matches(got[k:], expected[1:]) for k in range(len(got) + 1))
    return bool(got) and fnmatch.fnmatchcase(got[0], expected[0]) and matches(got[1:], expected[1:])


@pytest.mark.parametrize("path", GOLDEN, ids=[p.stem for p in GOLDEN])
def test_golden_transcript(robot, path):
    assert GOLDEN, "no golden transcripts"
    robot.usb.drain(0.1)
    for line, expected in parse(path):
        robot.usb.send(line)
        got = []
        while True:
            reply = robot.usb.readline(20)
            assert reply is not None, f"{path.name}: no final reply to {line!r} (got {got})"
            if reply.startswith("@") and not any(e.startswith("@") for e in expected):
                continue
            got.append(reply)
            if FINAL.match(reply):
                break
        assert matches(got, expected), f"{path.name}: {line!r}\n expected {expected}\n got      {got}"
