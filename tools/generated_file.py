"""Shared by the generators: write a generated file, or (--check) fail when it is stale."""
import sys
from pathlib import Path


def write_or_check(root: Path, dst: Path, text: str, argv) -> int:
    if "--check" in argv:
        if not dst.exists() or dst.read_text() != text:
            print(f"{dst.relative_to(root)} is stale: run 'make generate'", file=sys.stderr)
            return 1
        return 0
    dst.write_text(text)
    return 0
