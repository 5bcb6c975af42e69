"""Writes build/d1-data/: web-ui/ plus docs/protocol.json and config/arm.json, each gzipped.

The D1's LittleFS image (`pio run -e d1_mini -t uploadfs`) is made from that folder. Runs as
`make d1-data` (python3, stdlib only) and as a PlatformIO pre-script of env d1_mini.
Deterministic gzip (mtime 0), so the server's ETag (the gzip CRC) changes only with content.
"""
import gzip
import os
import shutil
import sys


def build(root: str) -> int:
    out = os.path.join(root, "build", "d1-data")
    shutil.rmtree(out, ignore_errors=True)
    sources = []
    web = os.path.join(root, "web-ui")
    for dirpath, _, files in os.walk(web):
        for name in files:
            if name.endswith(".md"):
                continue  # docs for developers, not for the browser
            full = os.path.join(dirpath, name)
            sources.append((full, os.path.relpath(full, web)))
    for extra in ("docs/protocol.json", "config/arm.json"):
        full = os.path.join(root, extra)
        if os.path.exists(full):
            sources.append((full, os.path.basename(extra)))
    total = 0
    for src, rel in sorted(sources, key=lambda s: s[1]):
        dst = os.path.join(out, rel + ".gz")
        os.makedirs(os.path.dirname(dst), exist_ok=True)
        with open(src, "rb") as f:
            data = f.read()
        packed = gzip.compress(data, compresslevel=9, mtime=0)
        with open(dst, "wb") as f:
            f.write(packed)
        total += len(packed)
    print(f"d1-data: {len(sources)} files, {total} bytes gzipped in {out}")
    return total


try:
    Import("env")  # noqa: F821 (PlatformIO's SCons: the build runs this before env d1_mini)
    build(env.subst("$PROJECT_DIR"))  # noqa: F821
except NameError:
    if __name__ == "__main__":
        build(sys.argv[1] if len(sys.argv) > 1 else os.getcwd())
