"""Training curves from a run's `metrics.csv`: mean curriculum level, success, falls and return
against env steps, one panel each.

    python -m stairdog.analysis.curve runs/stage1/metrics.csv --out docs/img/stage1_curve.png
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


def plot_curve(path: str | Path, out: str | Path, title: str | None = None) -> Path:
    """Write the curve figure of one run to `out` (PNG); returns its path."""
    data = read_curve(path)
    x = [v / 1e6 for v in data[X]]
    fig, axes = plt.subplots(1, len(PANELS), figsize=(4.0 * len(PANELS), 3.2))
    for ax, (col, name) in zip(axes, PANELS):
        ax.plot(x, data[col], lw=1.2)
        ax.set_title(name, fontsize=10)
        ax.set_xlabel("env steps (M)")
        ax.grid(alpha=0.3)
    fig.suptitle(title or str(path), fontsize=10)
    fig.tight_layout()
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m stairdog.analysis.curve", description=__doc__.splitlines()[0])
    p.add_argument("metrics", type=Path, help="a run's metrics.csv")
    p.add_argument("--out", type=Path, default=Path("curve.png"), help="output PNG (default curve.png)")
    p.add_argument("--title", help="figure title (default: the file's path)")
    args = p.parse_args(argv)
    try:
        print(plot_curve(args.metrics, args.out, args.title))
    except CurveError as e:
        p.error(str(e))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
