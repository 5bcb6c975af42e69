"""The few API actions whose spelling the kernel's table decides (solution type, gripper):
found in protocol.json by what its entries say, so nothing here hard-codes the table."""
from .errors import CommandInvalid

SOLUTION_TYPES = ("RR", "RL", "LR", "LL")


def _mentions(entry, *needles):
    text = " ".join(str(entry.get(k, "")) for k in ("summary", "help", "unit", "type", "name")).lower()
    return any(n in text for n in needles)


class Verbs:
    def __init__(self, table):
        self.table = table

    def type_word(self, code, type_):
        """The word that asks a Cartesian move for a solution type, e.g. `T2` or `TRR`."""
        type_ = str(type_).upper()
        if type_ not in SOLUTION_TYPES:
            raise CommandInvalid(f"type must be one of {', '.join(SOLUTION_TYPES)}, not {type_!r}")
        command = self.table.commands.get(code)
        for letter, word in (command.words.items() if command else []):
            if str(word.get("type", "")).lower() == "type" or _mentions(word, "solution type") \
                    or str(word.get("unit", "")).lower() == "type":
                kind = str(word.get("type", "")).lower()
                if kind in ("int", "uint", "index", "integer", "u8"):
                    return f"{letter}{SOLUTION_TYPES.index(type_)}"
                return f"{letter}{type_}"
        raise CommandInvalid(f"this kernel's {code} has no solution-type word (see docs/protocol.json)")

    def gripper(self, percent):
        p = float(percent)
        if not 0.0 <= p <= 100.0:
            raise CommandInvalid(f"gripper opening must be 0..100 %, not {percent}")
        for code, command in self.table.commands.items():
            entry = {"summary": command.summary, "help": command.help}
            if _mentions(entry, "gripper") and "S" in command.words and "P" not in command.words:
                return f"{code} S{p:g}"
        for code, command in self.table.commands.items():
            if "P" in command.words and "S" in command.words and _mentions(
                    {"summary": command.summary, "help": command.help}, "ft90m", "gripper"):
                index = self._gripper_index(command)
                return f"{code} P{index} S{p:g}"
        raise CommandInvalid("this kernel's table has no gripper command (see docs/protocol.json)")

    @staticmethod
    def _gripper_index(command):
        help_text = str(command.words["P"].get("help", "")).lower()
        # e.g. "0 = Z stage, 1 = gripper"
        for part in help_text.replace(";", ",").split(","):
            if "gripper" in part:
                digits = [c for c in part if c.isdigit()]
                if digits:
                    return int(digits[0])
        return 1


def check_mode_codes(table):
    """(on, off, codes): the kernel's check-mode switch (its summary says "check mode") and the
    commands worth sending through it: everything queued (moves, dwells, FT90M), the G modes
    (G90/G91), the type policy and motors on; never settings, waits, stops or motors off."""
    switch = next((c for c in table.commands.values() if "check mode" in c.summary.lower()), None)
    if switch is None or "S" not in switch.words:
        return None
    codes = set()
    for code, command in table.commands.items():
        flags = {str(f).lower() for f in command.flags}
        summary = command.summary.lower()
        if flags & {"waits", "settings"} or code == switch.code:
            continue
        if "queued" in flags or (code.startswith("G") and "sync" not in flags) \
                or "policy" in summary or summary.startswith("motors on"):
            codes.add(code)
    return f"{switch.code} S1", f"{switch.code} S0", codes
