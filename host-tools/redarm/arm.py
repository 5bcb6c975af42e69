"""The arm's description (config/arm.json), as numpy arrays the kinematics use."""
import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import InputError
from .paths import ARM_JSON


@dataclass(frozen=True)
class ArmModel:
    link_mm: np.ndarray  # (4,) l1..l4
    base_height_mm: float
    min_rad: np.ndarray  # (4,)
    max_rad: np.ndarray  # (4,)
    max_speed_rad_s: np.ndarray  # (4,)
    raw: dict = field(repr=False, compare=False, default_factory=dict)

    @property
    def reach_mm(self) -> float:
        return float(self.link_mm[:3].sum())


def arm_from_dict(data: dict) -> ArmModel:
    try:
        joints = data["joints"]
        link = np.asarray(data["link_mm"], dtype=float)
        arm = ArmModel(
            link_mm=link,
            base_height_mm=float(data["base_height_mm"]),
            min_rad=np.radians([j["min_deg"] for j in joints]),
            max_rad=np.radians([j["max_deg"] for j in joints]),
            max_speed_rad_s=np.radians([j.get("max_speed_deg_s", 300.0) for j in joints]),
            raw=data,
        )
    except (KeyError, TypeError, ValueError) as exc:
        raise InputError(f"arm description is malformed: {exc}") from None
    if link.shape != (4,) or not np.all(np.isfinite(link)) or np.any(link < 0):
        raise InputError("arm description: link_mm must be four finite lengths >= 0")
    if np.any(arm.min_rad > arm.max_rad):
        raise InputError("arm description: a joint has min_deg > max_deg")
    return arm


def load_arm(path: "str | Path | None" = None) -> ArmModel:
    """The arm from `path`, $REDARM_ARM, or the repository's config/arm.json."""
    path = Path(path or os.environ.get("REDARM_ARM") or ARM_JSON)
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise InputError(f"cannot read arm description {path}: {exc}") from None
    return arm_from_dict(data)


_DEFAULT = None


def default_arm() -> ArmModel:
    global _DEFAULT
    if _DEFAULT is None:
        _DEFAULT = load_arm()
    return _DEFAULT
