"""Training curves from runs' `metrics.csv`: mean curriculum level, success, falls and return
against env steps, one panel each; several runs are overlaid (one line each) for comparisons.

    python -m stairdog.analysis.curve runs/stage1/metrics.csv --out docs/img/stage1_curve.png
    python -m stairdog.analysis.curve runs/a/metrics.csv runs/b/metrics.csv --label a --label b --smooth 10
"""

from __future__ import annotations

import argparse
import csv
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# (column, panel title); env_steps is the x axis.
PANELS = [
    ("curriculum/mean_level", "mean terrain level"),
    ("episode/success", "goal reached (share of ended episodes)"),
    ("episode/fall", "falls (share of ended episodes)"),
    ("episode/return", "episode return"),
]
X = "env_steps"


class CurveError(ValueError):
    """A metrics file that cannot be plotted (missing, empty, or without the needed columns)."""


def read_curve(path: str | Path) -> dict[str, list[float]]:
    """The columns of `PANELS` and `env_steps` as floats (empty cells as NaN)."""
    path = Path(path)
    if not path.is_file():
        raise CurveError(f"{path}: no such metrics file")
    with path.open(newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise CurveError(f"{path}: no rows")
    need = [X] + [c for c, _ in PANELS]
    missing = [c for c in need if c not in rows[0]]
    if missing:
        raise CurveError(f"{path}: missing columns {', '.join(missing)}")

    def num(s: str) -> float:
        try:
            return float(s)
        except ValueError:
            return math.nan

    return {c: [num(r[c]) for r in rows] for c in need}


def smooth(values: list[float], window: int) -> list[float]:
    """Trailing mean over the last `window` finite values (NaN where none); `window` 1 is the
    identity."""
    if window < 1:
        raise CurveError(f"smoothing window must be >= 1, got {window}")
    out = []
    for i in range(len(values)):
        seen = [v for v in values[max(0, i - window + 1) : i + 1] if v == v]
        out.append(sum(seen) / len(seen) if seen else math.nan)
    return out


def plot_curve(
    path: str | Path | list[str | Path],
    out: str | Path,
    title: str | None = None,
    labels: list[str] | None = None,
    window: int = 1,
) -> Path:
    """Write the curve figure of one run, or of several overlaid, to `out` (PNG); returns its
    path. `labels` name the runs (default: each file's folder name); `window` smooths every
    curve by a trailing mean over that many iterations."""
    paths = [Path(p) for p in (path if isinstance(path, list) else [path])]
    if labels is not None and len(labels) != len(paths):
        raise CurveError(f"{len(labels)} labels for {len(paths)} metrics files")
    names = labels or [p.parent.name or str(p) for p in paths]
    runs = [read_curve(p) for p in paths]
    fig, axes = plt.subplots(1, len(PANELS), figsize=(4.0 * len(PANELS), 3.2))
    for data, name in zip(runs, names):
        x = [v / 1e6 for v in data[X]]
        for ax, (col, _) in zip(axes, PANELS):
            ax.plot(x, smooth(data[col], window), lw=1.2, label=name)
    for ax, (_, panel) in zip(axes, PANELS):
        ax.set_title(panel, fontsize=10)
        ax.set_xlabel("env steps (M)")
        ax.grid(alpha=0.3)
    if len(runs) > 1:
        axes[0].legend(fontsize=8)
    default_title = str(paths[0]) if len(paths) == 1 else " vs ".join(names)
    if window > 1:
        default_title += f" (trailing mean of {window} iterations)"
    fig.suptitle(title or default_title, fontsize=10)
    fig.tight_layout()
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m stairdog.analysis.curve", description=__doc__.splitlines()[0])
    p.add_argument("metrics", type=Path, nargs="+", help="runs' metrics.csv (several: overlaid)")
    p.add_argument("--out", type=Path, default=Path("curve.png"), help="output PNG (default curve.png)")
    p.add_argument("--title", help="figure title (default: the file's path, or the labels)")
    p.add_argument("--label", action="append", help="a run's legend name, once per file, in order (default: its folder)")
    p.add_argument("--smooth", type=int, default=1, metavar="N", help="trailing mean over N iterations (default 1: none)")
    args = p.parse_args(argv)
    try:
        print(plot_curve(list(args.metrics), args.out, args.title, args.label, args.smooth))
    except CurveError as e:
        p.error(str(e))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
