"""What the kernel reports, as dataclasses: the pose (M114), the status line (`?`), firmware info (M115)."""
from dataclasses import dataclass, field
import re

from .errors import ProtocolViolation

_PAIR_RE = re.compile(r"([A-Za-z_][A-Za-z0-9_]*):\s*(\S+)")


def _pairs(text: str) -> dict:
    """`X:10.0 Y: 5 type:RR` into {'X': '10.0', 'Y': '5', 'type': 'RR'} (Marlin puts spaces after colons)."""
    return {k: v for k, v in _PAIR_RE.findall(text)}


def _num(values, key, where):
    try:
        return float(values[key])
    except KeyError:
        raise ProtocolViolation(f"{where} has no {key}: value: `{values.get('_raw', '')}`") from None
    except ValueError:
        raise ProtocolViolation(f"{where}: {key}:{values[key]} is not a number") from None


def _opt(values, key):
    try:
        return float(values[key])
    except (KeyError, ValueError):
        return None


@dataclass
class Pose:
    """The tool pose and the joints, as M114 reports them (mm and degrees)."""
    x: float
    y: float
    z: float
    r: float
    a: float
    b: float
    c: float
    d: float
    type: str = None
    g: float = None
    extra: dict = field(default_factory=dict)

    @property
    def joints_deg(self):
        return (self.a, self.b, self.c, self.d)

    @property
    def measured_deg(self):
        """The angles the servos last reported (MA: .. MD:), or None when the kernel has none."""
        values = tuple(_opt(self.extra, k) for k in ("MA", "MB", "MC", "MD"))
        return None if None in values else values

    @classmethod
    def parse(cls, lines, tokens=None) -> "Pose":
        values = {k: v for k, v in (tokens or {}).items() if k not in ("Q", "N") and v is not None}
        for line in lines:
            values.update(_pairs(line))
        values["_raw"] = " | ".join(lines)
        where = "the M114 reply"
        keys = ("X", "Y", "Z", "R", "A", "B", "C", "D")
        nums = [_num(values, k, where) for k in keys]
        kind = values.get("type") or values.get("T")
        extra = {k: v for k, v in values.items() if k not in keys + ("type", "_raw", "G")}
        return cls(*nums, type=kind, g=_opt(values, "G"), extra=extra)


@dataclass
class Status:
    """One `@status` line: state, pose, joints, gripper, type, free queue slots; more keys in `extra`."""
    state: str
    x: float = None
    y: float = None
    z: float = None
    r: float = None
    a: float = None
    b: float = None
    c: float = None
    d: float = None
    g: float = None
    type: str = None
    free_slots: int = None
    extra: dict = field(default_factory=dict)
    raw: str = ""

    @property
    def joints_deg(self):
        return (self.a, self.b, self.c, self.d)

    @classmethod
    def parse(cls, event) -> "Status":
        t = dict(event.tokens)
        if "state" not in t:
            raise ProtocolViolation(f"status line without state: `{event.raw}`")
        q = _opt(t, "Q")
        known = {"state", "X", "Y", "Z", "R", "A", "B", "C", "D", "G", "type", "Q"}
        return cls(state=t["state"], x=_opt(t, "X"), y=_opt(t, "Y"), z=_opt(t, "Z"), r=_opt(t, "R"),
                   a=_opt(t, "A"), b=_opt(t, "B"), c=_opt(t, "C"), d=_opt(t, "D"), g=_opt(t, "G"),
                   type=t.get("type"), free_slots=None if q is None else int(q),
                   extra={k: v for k, v in t.items() if k not in known}, raw=event.raw)

    def as_dict(self) -> dict:
        out = {"state": self.state, "x_mm": self.x, "y_mm": self.y, "z_mm": self.z, "r_deg": self.r,
               "joints_deg": list(self.joints_deg), "gripper_pct": self.g, "type": self.type,
               "free_slots": self.free_slots}
        out.update({k: v for k, v in self.extra.items()})
        return out


@dataclass
class Info:
    """M115: the firmware's name and whatever else it says, as KEY:VALUE pairs."""
    name: str
    values: dict
    lines: list

    @classmethod
    def parse(cls, lines, tokens=None) -> "Info":
        values = {k: v for k, v in (tokens or {}).items() if k not in ("Q", "N") and v is not None}
        for line in lines:
            values.update(_pairs(line))
        name = values.get("FIRMWARE_NAME", "")
        return cls(name=name, values=values, lines=list(lines))


@dataclass
class Reach:
    """The kernel's answer to a reachability query (M2301): can a G0 get there, and how."""
    reachable: bool
    types: list = field(default_factory=list)  # the solution types that reach it
    joints_deg: tuple = None                   # the solution a G0 would take
    type: str = None
    error: str = None                          # why not (the error's name), when unreachable

    @classmethod
    def parse(cls, tokens) -> "Reach":
        t = dict(tokens)
        joints = tuple(_opt(t, k) for k in "ABCD")
        types = [x for x in (t.get("types") or "").split(",") if x and x != "none"]
        return cls(reachable=t.get("reach", "1") not in ("0", None), types=types,
                   joints_deg=None if None in joints else joints, type=t.get("type"))
