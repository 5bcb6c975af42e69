#!/usr/bin/env python3
"""Generates docs/protocol.json and docs/protocol.md from the kernel's one command table.

The table is the X-macro file firmware/mega-kernel/src/protocol/command_table.h. The C
preprocessor expands it (so shared word macros are resolved exactly as the firmware sees
them); this script reads the expansion, checks it, and renders both documents. The prose of
protocol.md lives in tools/protocol_md.template. `--check` fails when a checked-in copy is stale.
"""
import json
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SRC_DIR = ROOT / "firmware" / "mega-kernel" / "src"
TABLE = SRC_DIR / "protocol" / "command_table.h"
TEMPLATE = ROOT / "tools" / "protocol_md.template"
JSON_OUT = ROOT / "docs" / "protocol.json"
MD_OUT = ROOT / "docs" / "protocol.md"

SEP = "@@SEP@@"
PROBE = f"""
#include "protocol/command_table.h"
#define F(name, bit, json, help) @@FLAG name {SEP} bit {SEP} json {SEP} help @@END
REDARM_FLAGS(F)
#define XC(l, n, f, w, s, h) @@CMD l {SEP} n {SEP} f {SEP} w {SEP} s {SEP} h @@END
REDARM_COMMANDS(XC)
#define XE(code, name, text, meaning) @@ERR code {SEP} name {SEP} text {SEP} meaning @@END
REDARM_ERRORS(XE)
#define XR(byte, name, help) @@RT byte {SEP} name {SEP} help @@END
REDARM_REALTIME(XR)
#define XV(kind, help) @@EV kind {SEP} help @@END
REDARM_EVENTS(XV)
@@VER REDARM_PROTOCOL_VERSION @@END
@@MAX REDARM_LINE_MAX @@END
"""
STRING = re.compile(r'"((?:[^"\\]|\\.)*)"')
WORD_TYPES = {"float", "int", "type"}


class TableError(Exception):
    pass


def preprocess() -> str:
    with tempfile.NamedTemporaryFile("w", suffix=".cpp", delete=False) as f:
        f.write(PROBE)
        probe = f.name
    try:
        out = subprocess.run(["cpp", "-P", "-x", "c++", "-I", str(SRC_DIR), probe],
                             capture_output=True, text=True)
    finally:
        Path(probe).unlink()
    if out.returncode != 0:
        raise TableError("preprocessing the command table failed:\n" + out.stderr)
    return out.stdout


def c_string(field: str) -> str:
    parts = STRING.findall(field)
    if not parts and field.strip():
        raise TableError(f"expected a string literal, got {field.strip()!r}")
    return "".join(bytes(p, "utf-8").decode("unicode_escape") for p in parts)


def entries(text: str, tag: str):
    for m in re.finditer(rf"@@{tag} (.*?) @@END", text, re.S):
        yield [f.strip() for f in m.group(1).split(SEP)]


def parse_words(spec: str, where: str):
    words = []
    for item in filter(None, spec.split("|")):
        parts = item.split(":", 3)
        if len(parts) != 4 or len(parts[0]) != 1 or not parts[0].isupper():
            raise TableError(f"{where}: bad word spec {item!r}")
        letter, wtype, unit, help_text = parts
        if wtype not in WORD_TYPES:
            raise TableError(f"{where}: word {letter} has unknown type {wtype!r}")
        if any(w["letter"] == letter for w in words):
            raise TableError(f"{where}: word {letter} given twice")
        words.append({"letter": letter, "type": wtype, "unit": unit, "help": help_text})
    return words


def load_table() -> dict:
    text = preprocess()
    flags = {}
    for name, bit, json_name, help_text in entries(text, "FLAG"):
        flags[name] = (int(bit, 0), c_string(json_name), c_string(help_text))
    commands = []
    for letter, number, flag_expr, words, summary, help_text in entries(text, "CMD"):
        code = f"{letter}{int(number)}"
        names = [t for t in re.split(r"[\s|()]+", flag_expr) if t]
        unknown = [n for n in names if n not in flags]
        if unknown:
            raise TableError(f"{code}: unknown flags {unknown}")
        commands.append({
            "code": code,
            "summary": c_string(summary),
            "words": parse_words(c_string(words), code),
            "flags": [flags[n][1] for n in sorted(set(names), key=lambda n: flags[n][0])],
            "help": c_string(help_text),
        })
    codes = [c["code"] for c in commands]
    if len(set(codes)) != len(codes):
        raise TableError("a command code appears twice")
    errors = [{"code": int(code), "name": name, "text": c_string(t), "meaning": c_string(m)}
              for code, name, t, m in entries(text, "ERR")]
    if len({e["code"] for e in errors}) != len(errors):
        raise TableError("an error code appears twice")
    realtime = []
    for byte, name, help_text in entries(text, "RT"):
        ch = re.fullmatch(r"'(.)'", byte)
        if not ch:
            raise TableError(f"real-time byte {byte!r} is not a character literal")
        realtime.append({"byte": ch.group(1), "name": name, "help": c_string(help_text)})
    events = [{"kind": kind, "help": c_string(h)} for kind, h in entries(text, "EV")]
    version = int(re.search(r"@@VER (\d+) @@END", text).group(1))
    line_max = int(re.search(r"@@MAX (\d+) @@END", text).group(1))
    return {
        "protocol": "redarm",
        "version": version,
        "line_max": line_max,
        "commands": commands,
        "errors": errors,
        "realtime": realtime,
        "events": events,
        "flags": [{"name": j, "help": h} for _, (b, j, h) in
                  sorted(flags.items(), key=lambda kv: kv[1][0])],
    }


def md_escape(text: str) -> str:
    return text.replace("|", "\\|")


def render_md(table: dict) -> str:
    rows = ["| Code | Summary | Words | Flags |", "| --- | --- | --- | --- |"]
    for c in table["commands"]:
        words = " ".join(f"`{w['letter']}`" for w in c["words"]) or "-"
        rows.append(f"| [`{c['code']}`](#{c['code'].lower()}) | {md_escape(c['summary'])} "
                    f"| {words} | {', '.join(c['flags']) or '-'} |")
    details = []
    for c in table["commands"]:
        details.append(f"### {c['code']}\n\n{c['summary'][0].upper()}{c['summary'][1:]}."
                       + (f" {c['help']}" if c["help"] else "") + "\n")
        if c["words"]:
            details.append("| Word | Type | Unit | Meaning |\n| --- | --- | --- | --- |")
            for w in c["words"]:
                details.append(f"| `{w['letter']}` | {w['type']} | {w['unit'] or '-'} "
                               f"| {md_escape(w['help'])} |")
            details.append("")
        if c["flags"]:
            details.append("Flags: " + ", ".join(f"`{f}`" for f in c["flags"]) + ".\n")
    errors = ["| Code | Name | Reply text | Meaning |", "| --- | --- | --- | --- |"]
    errors += [f"| {e['code']} | `{e['name']}` | {e['text']} | {md_escape(e['meaning'])} |"
               for e in table["errors"]]
    realtime = ["| Byte | Name | Effect |", "| --- | --- | --- |"]
    realtime += [f"| `{r['byte']}` | {r['name']} | {md_escape(r['help'])} |"
                 for r in table["realtime"]]
    events = ["| Kind | When |", "| --- | --- |"]
    events += [f"| `@{e['kind']}` | {md_escape(e['help'])} |" for e in table["events"]]
    flags = ["| Flag | Meaning |", "| --- | --- |"]
    flags += [f"| `{f['name']}` | {f['help']} |" for f in table["flags"]]
    text = TEMPLATE.read_text()
    for key, value in {
        "VERSION": str(table["version"]), "LINE_MAX": str(table["line_max"]),
        "COMMAND_SUMMARY": "\n".join(rows), "COMMAND_DETAILS": "\n".join(details).rstrip(),
        "ERRORS": "\n".join(errors), "REALTIME": "\n".join(realtime),
        "EVENTS": "\n".join(events), "FLAGS": "\n".join(flags),
    }.items():
        text = text.replace("{{" + key + "}}", value)
    if "{{" in text:
        raise TableError("protocol_md.template has an unknown {{placeholder}}")
    return text


def main(argv) -> int:
    try:
        table = load_table()
        outputs = {JSON_OUT: json.dumps(table, indent=2) + "\n", MD_OUT: render_md(table)}
    except TableError as e:
        print(f"gen_protocol: {e}", file=sys.stderr)
        return 1
    if "--check" in argv:
        stale = [p for p, t in outputs.items() if not p.exists() or p.read_text() != t]
        for p in stale:
            print(f"{p.relative_to(ROOT)} is stale: run 'make generate'", file=sys.stderr)
        return 1 if stale else 0
    for path, text in outputs.items():
        path.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
