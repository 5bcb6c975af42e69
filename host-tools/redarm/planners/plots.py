"""PNG plots of the planners: arm poses over the workspace, obstacles, paths, Fig. 3.18."""
import numpy as np

from ..errors import InputError
from ..kinematics import TYPE_NAMES, fk, joint_points

TYPE_COLOURS = {"RR": "#1f77b4", "RL": "#ff7f0e", "LR": "#2ca02c", "LL": "#d62728"}


def _mpl():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _workspace(ax, arm):
    """The reachable disc's outline and the base, axes in mm."""
    r = arm.reach_mm
    a = np.linspace(-np.pi, np.pi, 361)
    ax.plot(r * np.cos(a), r * np.sin(a), color="0.85", lw=1, zorder=0)
    ax.plot([0], [0], "ks", ms=8, zorder=5)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.grid(alpha=0.25)


def _arm(ax, q, arm, colour, alpha=1.0, lw=2.5, label=None):
    p = joint_points(q, arm)
    ax.plot(p[:, 0], p[:, 1], "-o", color=colour, lw=lw, ms=3.5, alpha=alpha, label=label, zorder=4)


def _squares(ax, squares, colour="0.3", alpha=0.6, label="obstacle"):
    import matplotlib.patches as mp
    for i, (cx, cy, s) in enumerate(np.reshape(squares, (-1, 3))):
        ax.add_patch(mp.Rectangle((cx - s / 2, cy - s / 2), s, s, color=colour, alpha=alpha,
                                  label=label if i == 0 else None, zorder=3))


def _save(fig, path):
    try:
        fig.savefig(path, dpi=110, bbox_inches="tight")
    except (OSError, ValueError) as exc:
        raise InputError(f"cannot write plot {path}: {exc}") from None
    finally:
        _mpl().close(fig)


def _zones(ax, arm, resolution_mm=5.0):
    """The workspace zones (kin-py's exact zone map) as a pale background: grey by how many
    solution types reach each point, so zones 1 and 10 (one type) are the palest."""
    from ..analysis.zones import zone_map
    z = zone_map(resolution_mm, arm=arm)
    count = sum((z.mask >> t) & 1 for t in range(4)).astype(float)
    img = np.ma.masked_equal(count, 0)
    half = resolution_mm / 2
    extent = (z.x_mm[0] - half, z.x_mm[-1] + half, z.y_mm[0] - half, z.y_mm[-1] + half)
    ax.imshow(img, origin="lower", extent=extent, cmap="Greys", vmin=0, vmax=6, alpha=0.5,
              interpolation="nearest", zorder=0)
    ax.text(0.02, 0.98, "background: number of solution types (1 to 4, darker = more)",
            transform=ax.transAxes, ha="left", va="top", fontsize=7, color="0.35")


def plot_trajectory(path, out, layers, plans, arm):
    plt = _mpl()
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(14, 6))
    _workspace(ax, arm)
    _zones(ax, arm)
    xy = layers.xy
    ax.plot(xy[:, 0], xy[:, 1], "k--", lw=1, label="desired path")
    best = plans["optimal"]
    for i, (p, t) in enumerate(zip(xy, best.type_names()), start=1):
        ax.plot(*p, "o", color=TYPE_COLOURS[t], ms=7, zorder=6)
        ax.annotate(str(i), p, textcoords="offset points", xytext=(5, 4), fontsize=8)
    key = sorted({0, len(xy) - 1, *[i - 1 for i in best.type_changes], *best.type_changes})
    for k in key:
        _arm(ax, best.q[k], arm, TYPE_COLOURS[best.type_names()[k]], alpha=0.85)
    g = plans["greedy"]
    for i in g.type_changes:
        _arm(ax, g.q[i - 1], arm, "0.5", alpha=0.6, lw=1.5)
        _arm(ax, g.q[i], arm, "0.5", alpha=0.6, lw=1.5)
    for t, c in TYPE_COLOURS.items():
        ax.plot([], [], "o", color=c, label=f"optimal, {t}")
    ax.plot([], [], "-", color="0.5", label="greedy at its type change")
    ax.legend(loc="lower left", fontsize=8)
    ax.set_title(f"Least joint motion along the path ({out['solutions_total']} IK solutions)")
    styles = {"greedy": ("tab:red", "Greedy"), "one_change": ("tab:orange", "One type change"),
              "optimal": ("tab:green", "Optimal joint motion (exact DP)"),
              "fastest": ("tab:blue", "Fastest (exact DP on time)")}
    n = np.arange(1, len(xy) + 1)
    for name, (c, label) in styles.items():
        s = out.get(name)
        if not s:
            continue
        bx.plot(n, s["cumulative_time_s"], "-o", color=c, ms=4,
                label=f"{label}: {s['time_s']:.2f} s, changes after {s['type_changes'] or 'none'}")
        for i in s["type_changes"]:
            bx.axvline(i + 0.5, color=c, alpha=0.25, lw=3)
    bx.set_xlabel("path point")
    bx.set_ylabel("cumulative execution time (s)")
    bx.set_xticks(n)
    bx.grid(alpha=0.3)
    bx.legend(fontsize=8)
    bx.set_title("Execution time per approach (thesis Fig. 3.18)")
    _save(fig, path)


def plot_p2p(path, out, graph, res, arm):
    plt = _mpl()
    fig, ax = plt.subplots(figsize=(8, 8))
    _workspace(ax, arm)
    for t, c in TYPE_COLOURS.items():
        m = np.array([TYPE_NAMES[i] == t for i in graph.types])
        ax.scatter(graph.xy[m, 0], graph.xy[m, 1], s=6, color=c, alpha=0.5, label=f"vertices {t}")
    _squares(ax, graph.obstacles)
    ax.plot(*out["start_vertex"], "g*", ms=14, label="start vertex", zorder=7)
    ax.plot(*out["goal_vertex"], "r*", ms=14, label="goal vertex", zorder=7)
    if res["path"]:
        pxy = graph.xy[res["path"]]
        ax.plot(pxy[:, 0], pxy[:, 1], "k-", lw=1.5, label=f"path ({len(res['path'])} vertices)", zorder=6)
        for k in np.unique(np.linspace(0, len(res["path"]) - 1, 6).round().astype(int)):
            v = res["path"][k]
            _arm(ax, graph.q[v], arm, TYPE_COLOURS[TYPE_NAMES[graph.types[v]]], alpha=0.8)
    else:
        ax.text(0.5, 0.97, "no path: goal not connected to start", transform=ax.transAxes, ha="center", color="r")
    ax.legend(loc="lower left", fontsize=8)
    ax.set_title(f"Static obstacles: {out['vertices']} vertices, {out['edges']} edges")
    _save(fig, path)


def _dynamic_frame(ax, res, planner, sc, upto):
    txy = fk(planner.g.q[planner.g.traj], planner.arm)[:, :2]
    ax.plot(txy[:, 0], txy[:, 1], "-", color="tab:blue", lw=5, alpha=0.4, label="desired trajectory (eq. 4.3)")
    blocked = res["blocked_points"]
    if blocked:
        ax.plot(txy[blocked, 0], txy[blocked, 1], "o", color="tab:red", ms=4, label="blocked at some time")
    axy = res["xy"][: upto + 1]
    ax.plot(axy[:, 0], axy[:, 1], "-", color="tab:green", lw=1.5, label="executed (replanned) path")
    obs = [o for o in res["obstacles"][: upto + 1] if o]
    for i, o in enumerate(obs[::4]):
        _squares(ax, o, colour="0.4", alpha=0.15, label="obstacle over time" if i == 0 else None)
    if obs:
        _squares(ax, obs[-1], colour="k", alpha=0.7, label="obstacle now")
    _arm(ax, res["q"][upto], planner.arm, "tab:purple", label="arm")


def plot_dynamic(path, gif, res, planner, sc) -> dict:
    plt = _mpl()
    out = {}
    if path:
        fig, (ax, bx) = plt.subplots(1, 2, figsize=(14, 6), gridspec_kw={"width_ratios": [3, 2]})
        _workspace(ax, planner.arm)
        _dynamic_frame(ax, res, planner, sc, len(res["q"]) - 1)
        for k in np.unique(np.linspace(0, len(res["q"]) - 1, 5).round().astype(int)):
            _arm(ax, res["q"][k], planner.arm, "0.5", alpha=0.4, lw=1.5)
        ax.set_xlim(-60, 400)
        ax.set_ylim(-260, 300)
        ax.legend(loc="lower left", fontsize=8)
        ax.set_title(f"Dynamic obstacle: goal reached = {res['goal_reached']}")
        t = [r.at_s for r in planner.replans]
        ms = [r.time_s * 1e3 for r in planner.replans]
        bx.bar(range(1, len(ms) + 1), ms, color=["tab:green" if r.path else "tab:gray" for r in planner.replans])
        bx.set_xlabel("replan (green: path found, grey: none, arm waits)")
        bx.set_ylabel("time (ms)")
        bx.set_title(f"{len(ms)} replans between t = {min(t, default=0):.1f} s and {max(t, default=0):.1f} s")
        bx.grid(alpha=0.3)
        _save(fig, path)
        out["plot"] = path
    if gif:
        try:
            from matplotlib.animation import FuncAnimation, PillowWriter
            import PIL  # noqa: F401 (PillowWriter needs it)
        except ImportError:
            raise InputError("--gif needs pillow (pip install pillow)") from None
        fig, ax = plt.subplots(figsize=(7, 7))

        def frame(i):
            ax.clear()
            _workspace(ax, planner.arm)
            ax.set_xlim(-100, 380)
            ax.set_ylim(-250, 300)
            _dynamic_frame(ax, res, planner, sc, i)
            ax.set_title(f"move {i}")
        anim = FuncAnimation(fig, frame, frames=len(res["q"]))
        try:
            anim.save(gif, writer=PillowWriter(fps=10))
        except (OSError, ValueError) as exc:
            raise InputError(f"cannot write animation {gif}: {exc}") from None
        finally:
            plt.close(fig)
        out["gif"] = gif
    return out
