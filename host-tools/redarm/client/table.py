"""The kernel's machine-readable command table (docs/protocol.json): loading, and checking a line
against it before anything is sent."""
from dataclasses import dataclass
import json
import math
import re
from pathlib import Path

from .. import paths
from .errors import CommandInvalid, TableError

_WORD_RE = re.compile(r"([A-Za-z])([^A-Za-z\s]*)")
_COMPACT_RE = re.compile(r"^(?:[A-Za-z][-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+))+$")
_COMMENT_RE = re.compile(r"\([^)]*\)")
_CODE_RE = re.compile(r"^([A-Za-z])(\d+(?:\.\d+)?)$")
_INT_TYPES = {"int", "integer", "uint", "unsigned", "u8", "u16", "u32", "i16", "i32", "index"}
_FLOAT_TYPES = {"float", "number", "real", "double"}
_NO_VALUE_TYPES = {"flag", "none", "bool_flag"}


@dataclass
class Command:
    code: str
    summary: str
    words: dict  # letter -> the word's entry in the table
    flags: list
    help: str


class Table:
    """Commands, error codes, real-time bytes and event kinds of one protocol.json."""

    def __init__(self, doc: dict, source="protocol.json"):
        if not isinstance(doc, dict) or not isinstance(doc.get("commands"), list):
            raise TableError(f"{source}: not a redarm protocol table (no `commands` list)")
        self.source = str(source)
        self.version = doc.get("version")
        self.line_max = int(doc.get("line_max") or 96)
        self.rx_buffer = doc.get("rx_buffer")  # bytes of the kernel's receive ring, if told
        self.commands = {}
        for entry in doc["commands"]:
            try:
                code = str(entry["code"]).upper()
                words = {str(w["letter"]).upper(): w for w in entry.get("words", [])}
            except (KeyError, TypeError) as exc:
                raise TableError(f"{source}: malformed command entry {entry!r}") from exc
            self.commands[code] = Command(code, entry.get("summary", ""), words,
                                          list(entry.get("flags", [])), entry.get("help", ""))
        self.errors = {int(e["code"]): e for e in doc.get("errors", []) if "code" in e}
        self.realtime = {str(r["byte"]): r for r in doc.get("realtime", []) if "byte" in r}
        self.events = {str(e["kind"]): e for e in doc.get("events", []) if "kind" in e}

    @classmethod
    def load(cls, path=None) -> "Table":
        path = Path(path) if path else paths.PROTOCOL_JSON
        try:
            doc = json.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise TableError(f"{path}: the kernel's command table is missing "
                             "(`make generate` writes it from the firmware; or pass --protocol FILE)") from None
        except (OSError, ValueError) as exc:
            raise TableError(f"{path}: cannot read the command table: {exc}") from None
        return cls(doc, source=path)

    def error_name(self, code: int) -> str:
        return str(self.errors.get(code, {}).get("name", "unknown"))

    def error_text(self, code: int) -> str:
        return str(self.errors.get(code, {}).get("text", ""))

    def has(self, code: str) -> bool:
        return code.upper() in self.commands

    def normalise(self, line: str, lineno=None, source=None):
        """A user's line as it will be sent: comments stripped, code and letters in upper case,
        one space between words. Returns None for a line with nothing to send. Raises
        CommandInvalid (nothing sent) when the table rejects it."""
        text = _COMMENT_RE.sub(" ", line.split(";", 1)[0]).strip()
        if not text or text == "%":
            return None
        bad = _check_chars(text, self.realtime)
        if bad:
            raise CommandInvalid(bad, line=text, lineno=lineno, source=source)
        words = []
        for token in text.split():
            if _COMPACT_RE.match(token):  # `X10`, or words run together as in `G0X10Y20`
                words.extend(_WORD_RE.findall(token))
            elif token[0].isalpha():
                words.append((token[0], token[1:]))  # checked (and refused) as a value below
            else:
                raise CommandInvalid(f"cannot read `{token}` as a G-code word",
                                     line=text, lineno=lineno, source=source)
        code = (words[0][0] + words[0][1]).upper()
        if not _CODE_RE.match(code):
            raise CommandInvalid(f"a line must start with a command such as G0 or M114, not `{code}`",
                                 line=text, lineno=lineno, source=source)
        code = _canonical_code(code)
        if code[0] == "N":
            raise CommandInvalid("line numbers and checksums are added by the client",
                                 line=text, lineno=lineno, source=source)
        command = self.commands.get(code)
        if command is None:
            raise CommandInvalid(f"unknown command {code} (not in {Path(self.source).name})",
                                 line=text, lineno=lineno, source=source)
        out, seen = [code], set()
        for letter, value in words[1:]:
            letter = letter.upper()
            reason = self._check_word(command, letter, value, seen)
            if reason:
                raise CommandInvalid(reason, line=text, lineno=lineno, source=source)
            seen.add(letter)
            if str(command.words[letter].get("type", "")).lower() == "type":
                value = value.upper()
            out.append(letter + value)
        for letter, word in command.words.items():
            if word.get("required") and letter not in seen:
                raise CommandInvalid(f"{code} needs {letter}", line=text, lineno=lineno, source=source)
        normal = " ".join(out)
        # room for `N<n> ` and `*<xor>` as well
        if len(normal) + 14 > self.line_max:
            raise CommandInvalid(f"line longer than the kernel's {self.line_max} characters",
                                 line=text, lineno=lineno, source=source)
        return normal

    @staticmethod
    def _check_word(command, letter, value, seen):
        word = command.words.get(letter)
        if word is None:
            allowed = " ".join(sorted(command.words)) or "no words"
            return f"{command.code} takes no {letter} word (it takes {allowed})"
        if letter in seen:
            return f"{letter} given twice"
        kind = str(word.get("type", "float")).lower()
        if kind in _NO_VALUE_TYPES:
            return f"{letter} takes no value" if value else None
        if not value and not word.get("optional_value"):
            return f"{letter} needs a value"
        if kind == "type":  # a solution type name, e.g. TRR (M2300 also takes ANY and KEEP)
            names = _type_names(word)
            return None if value.upper() in names else f"{letter}{value}: not one of {', '.join(names)}"
        if kind in _FLOAT_TYPES or kind in _INT_TYPES or kind == "bool":
            try:
                number = float(value)
            except ValueError:
                return f"{letter}{value}: not a number"
            if not math.isfinite(number):
                return f"{letter}{value}: not a finite number"
            if (kind in _INT_TYPES or kind == "bool") and number != int(number):
                return f"{letter}{value}: must be a whole number"
            if kind in {"uint", "unsigned", "u8", "u16", "u32", "index"} and number < 0:
                return f"{letter}{value}: must not be negative"
            if kind == "bool" and number not in (0, 1):
                return f"{letter}{value}: must be 0 or 1"
            low, high = word.get("min"), word.get("max")
            if low is not None and number < low or high is not None and number > high:
                unit = word.get("unit", "")
                return f"{letter}{value}: outside {low}..{high} {unit}".rstrip()
        return None


def _type_names(word):
    """The names a `type` word takes: those its help lists, else the four solution types."""
    found = re.findall(r"\b(RR|RL|LR|LL|ANY|KEEP)\b", str(word.get("help", "")))
    return list(dict.fromkeys(found)) or ["RR", "RL", "LR", "LL"]


def _canonical_code(code: str) -> str:
    """G00 and G0 are one command; the table spells it without leading zeros."""
    letter, number = code[0], code[1:]
    whole, dot, frac = number.partition(".")
    return letter + str(int(whole)) + (dot + frac if dot else "")


def _check_chars(text, realtime):
    for ch in text:
        if ord(ch) < 32 or ord(ch) > 126:
            return f"non-printable character {ch!r}"
        if ch in realtime or ch in "!?*":
            return f"`{ch}` cannot be inside a line (the kernel acts on it at once)" if ch != "*" else \
                "`*` cannot be inside a line (checksums are added by the client)"
    return None
