"""Obstacles from frame to frame: identities by nearest neighbour, velocity, appear/disappear.

A track survives `max_missed` frames without a detection (a blink of glare or a hand passing
over it) before it is reported gone. Velocity is a finite difference smoothed exponentially;
the replanner's reaction-time margin uses the speed.
"""
from dataclasses import dataclass

import numpy as np


@dataclass
class Track:
    id: int
    x_mm: float
    y_mm: float
    side_mm: float
    vx_mm_s: float = 0.0
    vy_mm_s: float = 0.0
    t_s: float = 0.0
    missed: int = 0
    frames: int = 1

    @property
    def speed_mm_s(self) -> float:
        return float(np.hypot(self.vx_mm_s, self.vy_mm_s))

    def as_dict(self) -> dict:
        return {"id": self.id, "x_mm": round(self.x_mm, 2), "y_mm": round(self.y_mm, 2),
                "side_mm": round(self.side_mm, 2), "vx_mm_s": round(self.vx_mm_s, 1),
                "vy_mm_s": round(self.vy_mm_s, 1), "speed_mm_s": round(self.speed_mm_s, 1),
                "missed_frames": self.missed}


class Tracker:
    def __init__(self, gate_mm=80.0, max_missed=2, smoothing=0.5):
        self.gate_mm, self.max_missed, self.alpha = float(gate_mm), int(max_missed), float(smoothing)
        self.tracks, self._next = [], 1

    def update(self, obstacles, t_s) -> list:
        """obstacles: objects with x_mm, y_mm, side_mm. Returns the events of this frame:
        {"event": "appear"|"disappear", "id", "x_mm", "y_mm"}."""
        events, free = [], list(range(len(obstacles)))
        pairs = sorted(((np.hypot(o.x_mm - tr.x_mm, o.y_mm - tr.y_mm), ti, oi)
                        for ti, tr in enumerate(self.tracks) for oi, o in enumerate(obstacles)))
        used_t = set()
        for d, ti, oi in pairs:  # greedy nearest pairs inside the gate
            if d > self.gate_mm or ti in used_t or oi not in free:
                continue
            used_t.add(ti)
            free.remove(oi)
            tr, o = self.tracks[ti], obstacles[oi]
            dt = t_s - tr.t_s
            if dt > 0:
                vx, vy = (o.x_mm - tr.x_mm) / dt, (o.y_mm - tr.y_mm) / dt
                a = self.alpha if tr.frames > 1 else 1.0
                tr.vx_mm_s = a * vx + (1 - a) * tr.vx_mm_s
                tr.vy_mm_s = a * vy + (1 - a) * tr.vy_mm_s
            tr.x_mm, tr.y_mm, tr.side_mm, tr.t_s = o.x_mm, o.y_mm, o.side_mm, t_s
            tr.missed, tr.frames = 0, tr.frames + 1
        keep = []
        for ti, tr in enumerate(self.tracks):
            if ti not in used_t:
                tr.missed += 1
                if tr.missed > self.max_missed:
                    events.append({"event": "disappear", "id": tr.id, "x_mm": round(tr.x_mm, 2), "y_mm": round(tr.y_mm, 2)})
                    continue
            keep.append(tr)
        for oi in free:
            o = obstacles[oi]
            tr = Track(self._next, o.x_mm, o.y_mm, o.side_mm, t_s=t_s)
            self._next += 1
            keep.append(tr)
            events.append({"event": "appear", "id": tr.id, "x_mm": round(tr.x_mm, 2), "y_mm": round(tr.y_mm, 2)})
        self.tracks = keep
        return events

    def visible(self) -> list:
        """Tracks seen in this frame."""
        return [t for t in self.tracks if t.missed == 0]

    def squares(self) -> list:
        """(cx, cy, side) of every live track, for the planner (a missed track still blocks)."""
        return [(t.x_mm, t.y_mm, t.side_mm) for t in self.tracks]
