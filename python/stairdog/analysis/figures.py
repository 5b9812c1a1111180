"""The paper's result figures as PNG: Figs. 2-7 (test level vs each metric, one line per stair
type) and Fig. 9 (success of the stage-1 policy vs each type's stage-2 policy at level 3)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402

from stairdog.analysis.results import Row, is_defined  # noqa: E402

TERRAIN_ORDER = ["straight", "lshaped", "spiral", "pyramid"]
"""Legend order of the stair types."""
TERRAIN_LABELS = {"straight": "Straight", "lshaped": "L-shaped", "spiral": "Spiral", "pyramid": "Pyramid"}
TERRAIN_COLORS = {"straight": "#1f77b4", "lshaped": "#ff7f0e", "spiral": "#2ca02c", "pyramid": "#7f7f7f"}


@dataclass(frozen=True)
class LevelFigure:
    """One of Figs. 2-7."""

    number: int
    column: str
    ylabel: str
    title: str
    scale: float = 1.0


LEVEL_FIGURES = [
    LevelFigure(2, "success_rate", "Success rate (%)", "Levels vs. Success Rate", 100.0),
    LevelFigure(3, "mean_lin_vel_mps", "Mean linear velocity (m/s)", "Levels vs. Linear Velocity"),
    LevelFigure(4, "climb_rate_mps", "Climb rate (m/s)", "Levels vs. Climb Rate"),
    LevelFigure(5, "pos_error_m", "Position error (m)", "Levels vs. Position Error"),
    LevelFigure(6, "heading_error_rad", "Heading error (rad)", "Levels vs. Heading Error"),
    LevelFigure(7, "mean_power_w", "Mean power (W)", "Levels vs. Power"),
]
"""Figs. 2-7 of the paper, in order."""


def _terrains(rows: list[Row]) -> list[str]:
    present = {r.terrain for r in rows}
    return [t for t in TERRAIN_ORDER if t in present] + sorted(present - set(TERRAIN_ORDER))


def _file_name(fig: LevelFigure) -> str:
    return f"fig{fig.number}_{fig.column}.png"


def plot_level_figure(rows: list[Row], fig: LevelFigure, out: Path) -> Path:
    """Level vs `fig.column`, one line per stair type; success also shows its 95% interval."""
    f, ax = plt.subplots(figsize=(5.0, 3.6), dpi=150)
    levels = sorted({r.level for r in rows})
    for terrain in _terrains(rows):
        pts = sorted((r for r in rows if r.terrain == terrain), key=lambda r: r.level)
        xs = [r.level for r in pts if is_defined(r[fig.column])]
        ys = [fig.scale * r[fig.column] for r in pts if is_defined(r[fig.column])]
        color = TERRAIN_COLORS.get(terrain)
        ax.plot(xs, ys, marker="o", color=color, label=TERRAIN_LABELS.get(terrain, terrain))
        if fig.column == "success_rate":
            lo = [fig.scale * r["success_ci_low"] for r in pts]
            hi = [fig.scale * r["success_ci_high"] for r in pts]
            ax.fill_between([r.level for r in pts], lo, hi, color=color, alpha=0.15, linewidth=0)
    risers = {r.level: r["riser_m"] for r in rows}
    ax.set_xticks(levels, [f"{lv}\n{100 * risers[lv]:.0f} cm" for lv in levels])
    ax.set_xlabel("Level (riser height)")
    ax.set_ylabel(fig.ylabel)
    ax.set_title(f"Fig. {fig.number}: {fig.title}", fontsize=10)
    if fig.column == "success_rate":
        ax.set_ylim(-2, 102)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    f.tight_layout()
    path = out / _file_name(fig)
    f.savefig(path)
    plt.close(f)
    return path


def plot_level_figures(rows: list[Row], out: str | Path) -> list[Path]:
    """Figs. 2-7 into folder `out`; returns the files written."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    if not rows:
        raise ValueError("metrics.csv has no rows")
    return [plot_level_figure(rows, fig, out) for fig in LEVEL_FIGURES]


def plot_stage_comparison(rows: list[Row], out: str | Path) -> Path:
    """Fig. 9: per stair type, success of the stage-1 policy next to its stage-2 policy, with
    95% intervals as error bars."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    if not rows:
        raise ValueError("stages.csv has no rows")
    terrains = _terrains(rows)
    f, ax = plt.subplots(figsize=(5.5, 3.6), dpi=150)
    width = 0.38
    for k, (stage, label, color) in enumerate([(1, "Stage 1 (pyramid)", "#9467bd"), (2, "Stage 2 (terrain-specific)", "#17becf")]):
        xs, ys, err = [], [], [[], []]
        for i, t in enumerate(terrains):
            match = [r for r in rows if r.terrain == t and r.stage == stage]
            if not match:
                continue
            r = match[0]
            xs.append(i + (k - 0.5) * width)
            ys.append(100 * r["success_rate"])
            err[0].append(100 * (r["success_rate"] - r["success_ci_low"]))
            err[1].append(100 * (r["success_ci_high"] - r["success_rate"]))
        ax.bar(xs, ys, width, yerr=err, capsize=3, color=color, label=label)
    levels = sorted({r.level for r in rows})
    ax.set_xticks(range(len(terrains)), [TERRAIN_LABELS.get(t, t) for t in terrains])
    ax.set_ylabel("Success rate (%)")
    ax.set_ylim(0, 105)
    ax.set_title(f"Fig. 9: Terrains vs. Success Rate (level {', '.join(map(str, levels))})", fontsize=10)
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=8)
    f.tight_layout()
    path = out / "fig9_stage_comparison.png"
    f.savefig(path)
    plt.close(f)
    return path
