"""Live replanning (thesis ch. 4 "Real time obstacle avoidance"): camera -> obstacles in mm ->
the planners' DynamicPlanner -> one joint move per frame to the robot, back on the desired
trajectory as soon as it is free.

One frame, one decision, one move: the loop sends the planner's step as `G0 A B C D` and
waits for it to finish (M400) before it looks again, so the arm is always where the planner
believes it is (its contract: each Step is executed before the next call). The obstacle's
speed, from the tracker, grows its square by the reaction-time margin. When the loop can no
longer see (camera lost, video over before the goal, frames that cannot be trusted for too
long) it stops the arm (`!`) and says why: a FollowStopped error, never a trace.
"""
import time
from dataclasses import dataclass

import numpy as np

from ..errors import RedarmError
from ..kinematics import fk, joint_points
from .annotate import annotate
from .sources import SourceLost


class FollowStopped(RedarmError):
    """The loop stopped the arm before the goal (and says why)."""


@dataclass
class FollowConfig:
    max_obstacles: int = 6  # more regions than this: the frame is not trusted (glare, clutter)
    untrusted_frames: int = 5  # ... for this many frames in a row: stop
    speed_deg_s: float = 0.0  # 0: the kernel's own joint speed


def _line(q_rad):
    deg = np.degrees(np.asarray(q_rad, dtype=float))
    d = deg[3] if len(deg) > 3 else 0.0
    return f"G0 A{deg[0]:.3f} B{deg[1]:.3f} C{deg[2]:.3f} D{d:.3f}"


class FollowLoop:
    def __init__(self, planner, locator, tracker, robot, config=None, sink=None, emit=None, on_move=None):
        self.planner, self.locator, self.tracker, self.robot = planner, locator, tracker, robot
        self.cfg = config or FollowConfig()
        self.sink, self.emit, self.on_move = sink, emit, on_move
        self.frames, self.moves, self.replans, self.untrusted = 0, 0, 0, 0
        self.latency_ms = []  # frame in hand -> replanned command's first byte handed to the wire
        self._tx_s = None
        link = getattr(robot, "link", None)
        if link is not None and hasattr(link, "raw_listeners"):
            link.raw_listeners.append(self._on_tx)

    def _on_tx(self, direction, text):
        if direction == "tx" and self._tx_s is None and text.lstrip("N0123456789 ").startswith("G0"):
            self._tx_s = time.perf_counter()

    def start(self):
        """Motors on, then to the trajectory's first configuration."""
        self.robot.motors_on()
        self.robot.send(_line(self.planner.current_q))
        self.robot.wait()

    def _stop(self, why):
        try:
            self.robot.stop()
        except RedarmError:
            pass  # the robot went away too: nothing more we can do from here
        raise FollowStopped(f"{why}; the arm was stopped")

    def run(self, source) -> dict:
        try:
            for index, t_s, frame in source.frames():
                self.frame(index, t_s, frame)
                if self.planner.at_goal:
                    break
        except SourceLost as exc:
            self._stop(str(exc))
        except KeyboardInterrupt:
            self._stop("interrupted")
        except FollowStopped:
            raise
        except RedarmError as exc:
            self._stop(str(exc))
        except Exception:  # a bug of ours: the arm must not keep moving blind while it unwinds
            try:
                self.robot.stop()
            finally:
                raise
        if not self.planner.at_goal:
            self._stop(f"{source.name} ended after {self.frames} frames, before the goal: the loop can no longer see")
        return self.summary()

    def frame(self, index, t_s, frame) -> dict:
        t0 = time.perf_counter()
        found = self.locator.locate(frame)
        record = {"frame": index, "t_s": round(t_s, 4)}
        if len(found) > self.cfg.max_obstacles:
            self.untrusted += 1
            record.update(warning=f"{len(found)} regions found (more than {self.cfg.max_obstacles}): frame not "
                                  "trusted, the arm holds", obstacles=len(found))
            if self.untrusted >= self.cfg.untrusted_frames:
                self._emit(record)
                self._stop(f"{self.untrusted} frames in a row with too many regions ({len(found)}): "
                           "check the colour range and the lighting")
            self._emit(record)
            self.frames += 1
            return record
        self.untrusted = 0
        events = self.tracker.update(found, t_s)
        t1 = time.perf_counter()
        self.planner.update_obstacles(self.tracker.squares(), now_s=t_s)
        step = self.planner.step()
        t2 = time.perf_counter()
        record.update(obstacles=[t.as_dict() for t in self.tracker.visible()], events=events)
        if step is not None and not step.waiting:
            line = _line(step.q)
            self._tx_s = None
            self.robot.send(line)
            acked = time.perf_counter()
            sent = self._tx_s or acked  # a robot object without a link: the ok's time
            if step.replanned:
                self.replans += 1
                self.latency_ms.append((sent - t0) * 1e3)
            self.robot.wait()
            self.moves += 1
            if self.on_move:
                self.on_move(index, t_s, step)
            record.update(command=line, replanned=step.replanned, on_trajectory=step.on_trajectory,
                          latency_ms=round((sent - t0) * 1e3, 3),
                          timing_ms={"detect": round((t1 - t0) * 1e3, 3), "plan": round((t2 - t1) * 1e3, 3),
                                     "to_wire": round((sent - t2) * 1e3, 3), "ok": round((acked - sent) * 1e3, 3)})
        else:
            record.update(command=None, waiting=step is not None, at_goal=self.planner.at_goal)
        self.frames += 1
        if self.sink is not None:
            self.sink.write(self.view(frame, found))
        self._emit(record)
        return record

    def view(self, frame, found):
        p = self.planner
        traj_q = p.g.q[p.g.traj]
        desired = fk(traj_q, p.arm)[:, :2]
        blocked = desired[p.blocked_points()] if len(p.blocked_points()) else None
        plan = fk(p.g.q[[p.current] + list(p.plan)], p.arm)[:, :2] if p.plan else None
        arm = joint_points(p.current_q, p.arm)[..., :2].reshape(-1, 2)
        overlay = {"desired": desired, "blocked": blocked, "plan": plan, "arm": arm}
        state = "replanning" if p.plan and p.current not in set(p.g.traj.tolist()) else "on trajectory"
        return annotate(frame, self.locator.cal, found, overlay, f"frame {self.frames}  {state}")

    def _emit(self, record):
        if self.emit:
            self.emit(record)

    def summary(self) -> dict:
        lat = np.array(self.latency_ms)
        return {"goal_reached": bool(self.planner.at_goal), "frames": self.frames, "moves": self.moves,
                "replans": self.replans,
                "replan_latency_ms": {"median": round(float(np.median(lat)), 3) if len(lat) else None,
                                      "max": round(float(lat.max()), 3) if len(lat) else None}}
