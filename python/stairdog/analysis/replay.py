"""`python -m stairdog.analysis.replay FILE.mcap --out traj.png`: plot one recorded episode.

Left, a top view: the staircase height map (the `/scene` mesh seen from above), the centerline,
the goal and the base path. Right, base height, speed and mechanical power over time. The file's
CRCs are checked first. Exit codes: 0 written; 2 unreadable file or no such episode.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402

from stairdog.analysis.mcap_read import Episode, check_crcs, read_episodes  # noqa: E402


def _height_map(ax: plt.Axes, ep: Episode) -> None:
    """Draw the mesh's triangles from below to above (painter's order), coloured by height:
    what remains visible is the top surface, i.e. the height map. Colours span the floor to the
    top of the flight (the centerline's highest point); walls above it saturate."""
    if len(ep.mesh_indices) == 0:
        return
    tris = ep.mesh_points[ep.mesh_indices]  # [T, 3, 3]
    top = tris[:, :, 2].max(axis=1)
    order = np.argsort(top, kind="stable")
    tris, top = tris[order], top[order]
    polys = PolyCollection(tris[:, :, :2], array=top, cmap="viridis", edgecolors="none", antialiased=False)
    lo = 0.0 if top.max() >= 0.0 else top.min()
    hi = ep.centerline[:, 2].max() if len(ep.centerline) else top.max()
    polys.set_clim(lo, max(hi, lo + 1e-3))
    ax.add_collection(polys)
    plt.colorbar(polys, ax=ax, label="terrain height (m)", shrink=0.8)


def _view(ax: plt.Axes, ep: Episode, path: np.ndarray, margin_m: float = 1.5) -> None:
    """Frame the stairs (centerline), the path and the goal, not the whole floor slab."""
    xy = [ep.centerline[:, :2]] if len(ep.centerline) else []
    if len(path):
        xy.append(path[:, :2])
    xy.append(np.array([ep.goal[:2]]))
    pts = np.concatenate(xy)
    ax.set_xlim(pts[:, 0].min() - margin_m, pts[:, 0].max() + margin_m)
    ax.set_ylim(pts[:, 1].min() - margin_m, pts[:, 1].max() + margin_m)


def plot_episode(ep: Episode, out: str | Path) -> Path:
    """Write the figure of `ep` to `out` (PNG)."""
    out = Path(out)
    fig = plt.figure(figsize=(11, 5.5), dpi=130)
    grid = fig.add_gridspec(3, 2, width_ratios=[1.4, 1.0])
    top = fig.add_subplot(grid[:, 0])
    _height_map(top, ep)
    if len(ep.centerline):
        top.plot(ep.centerline[:, 0], ep.centerline[:, 1], "--", color="#1f5fd6", lw=1.2, label="centerline")
    path = np.array(ep.base_xyz) if ep.base_xyz else np.zeros((0, 3))
    if len(path):
        top.plot(path[:, 0], path[:, 1], color="#d62728", lw=1.8, label="base path")
        top.plot(path[0, 0], path[0, 1], "o", color="#d62728", label="start")
    if ep.waypoints:
        wp = np.array(ep.waypoints)
        top.plot(wp[:, 1], wp[:, 2], ".", color="#f08c1a", ms=3, label="observed waypoint")
    gx, gy, gyaw = ep.goal
    top.plot(gx, gy, "*", color="#2ca02c", ms=14, label="goal")
    top.annotate("", xy=(gx + 0.4 * np.cos(gyaw), gy + 0.4 * np.sin(gyaw)), xytext=(gx, gy), arrowprops={"arrowstyle": "->", "color": "#2ca02c", "lw": 2})
    _view(top, ep, path)
    top.set_aspect("equal")
    top.set_xlabel("x (m)")
    top.set_ylabel("y (m)")
    outcome = ep.end_reason or "cut short"
    top.set_title(f"{ep.terrain} level {ep.level}, episode {ep.index}: {outcome}", fontsize=10)
    top.legend(fontsize=7, loc="best")
    t = ep.series("t_s") if ep.steps else np.zeros(0)
    panels = [("base_height_m", "base height (m)"), ("speed_mps", "speed (m/s)"), ("power_w", "power (W)")]
    for row, (key, label) in enumerate(panels):
        ax = fig.add_subplot(grid[row, 1])
        if ep.steps:
            ys = ep.series(key)
            # the last step's record has no pose (the env had reset): leave it out of pose series
            keep = slice(None) if key == "power_w" or not ep.steps[-1]["done"] else slice(0, -1)
            ax.plot(t[keep], ys[keep], lw=1.2)
        ax.set_ylabel(label, fontsize=8)
        ax.grid(alpha=0.3)
        if row == len(panels) - 1:
            ax.set_xlabel("time (s)")
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)
    return out


def main(argv: list[str] | None = None) -> int:
    """Run the command; returns the exit code."""
    p = argparse.ArgumentParser(prog="python -m stairdog.analysis.replay", description=__doc__.split("\n")[0])
    p.add_argument("file", type=Path, help="an MCAP file written by `eval --record`")
    p.add_argument("--out", type=Path, default=Path("traj.png"), help="output PNG (default traj.png)")
    p.add_argument("--episode", type=int, default=0, help="which recorded episode (default 0, the first)")
    args = p.parse_args(sys.argv[1:] if argv is None else argv)
    try:
        check_crcs(args.file)
        episodes = read_episodes(args.file)
    except Exception as e:  # the mcap package raises several unrelated types for a bad file
        print(f"error: {args.file}: cannot read it as an eval recording: {e}", file=sys.stderr)
        return 2
    if not 0 <= args.episode < len(episodes):
        print(f"error: {args.file} holds {len(episodes)} episodes; --episode {args.episode} is not one", file=sys.stderr)
        return 2
    print(f"wrote {plot_episode(episodes[args.episode], args.out)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
