"""Training curves of A/B arms side by side at equal iterations (docs/training.md, Log).

    python tools/ab_curves.py runs/a/metrics.csv runs/b/metrics.csv --window 60 [--upto 400]
    python tools/ab_curves.py runs/a/metrics.csv runs/b/metrics.csv --since 6136 --steps-windows 4

Prints a Markdown table: per window of iterations and per arm, the mean curriculum level, and
the goal, fall, tilt-fall and wall-touching-fall fractions of the episodes that ended in the
window (`stairdog.metrics.merge_rows`: weighted by the episodes each iteration ended; rows logged
before a column existed count for none of it), and `fall0-4`, the fall fraction of the episodes
that ended on curriculum levels 0-4 (issue 16's stage-1 measure, from the per-level columns;
NaN where a run logged none). Windows of iterations need arms that share the batch (env steps per
iteration); for arms that do not (a branch with more envs), `--steps-windows N --since ITER` cuts
the env steps from the branch point ITER (the first arm's env steps there) to the shortest arm's
last into N equal windows, drops every arm's rows up to ITER, and gives each window's last
iteration per arm (where to find checkpoints at equal env steps). A window where an arm has no
rows yet shows `-`. With `--distance`, a second table
gives for every arm after the first the mean over the windows both have of |arm - first arm|, per
column: with the first two arms two seeds of one setting, the second row is the seed-to-seed
noise the others are measured against.
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
from pathlib import Path

from stairdog.metrics import merge_rows

COLUMNS = {
    "level": "curriculum/mean_level",
    "goal": "episode/success",
    "fall": "episode/fall",
    "tilt": "episode/fall_tilt",
    "wall": "episode/fall_wall",
}
LOW_LEVELS = range(5)  # the levels of the `fall0-4` column
NAMES = [*COLUMNS, "fall0-4"]


def load(path: Path) -> list[dict[str, float]]:
    """Rows of a trainer's `metrics.csv` as floats (empty cells as NaN)."""
    with path.open(newline="") as f:
        return [{k: float(v) if v else math.nan for k, v in r.items()} for r in csv.DictReader(f)]


def low_level_falls(merged: dict[str, float]) -> float:
    """Falls over episodes ended on levels 0-4 of one merged row; NaN without such episodes."""
    ended = [float(merged.get(f"curriculum/ended_level_{k}", 0.0) or 0.0) for k in LOW_LEVELS]
    falls = [float(merged.get(f"curriculum/fall_level_{k}", math.nan)) for k in LOW_LEVELS]
    pairs = [(n, f) for n, f in zip(ended, falls) if n > 0 and math.isfinite(f)]
    total = sum(n for n, _ in pairs)
    return sum(n * f for n, f in pairs) / total if total > 0 else math.nan


def in_window(row: dict[str, float], lo: float, hi: float, key: str) -> bool:
    """Iterations [lo, hi); env steps (lo, hi], as a row's count is the total at its end."""
    v = row[key]
    return lo < v <= hi if key == "env_steps" else lo <= v < hi


def window_values(rows: list[dict[str, float]], lo: float, hi: float, key: str = "iteration") -> list[float] | None:
    """One arm's level / goal / fall / tilt / wall / fall0-4 for the window's rows (`in_window`);
    None without rows."""
    sel = [r for r in rows if in_window(r, lo, hi, key)]
    if not sel:
        return None
    m = merge_rows(sel)
    return [float(m.get(col, math.nan)) for col in COLUMNS.values()] + [low_level_falls(m)]


def window_cell(rows: list[dict[str, float]], lo: float, hi: float, key: str = "iteration") -> str:
    """One arm's cell for a window: level / goal / fall / tilt / wall / fall0-4, or `-`."""
    vals = window_values(rows, lo, hi, key)
    return "-" if vals is None else " / ".join(f"{v:.2f}" for v in vals)


def distances(arms: list[list[dict[str, float]]], windows: list[tuple[float, float]], key: str = "iteration") -> list[list[float]]:
    """For each arm after the first: per column, the mean over windows (where both arms have rows
    and a finite value) of |arm - first arm|; NaN where no window qualifies."""
    first = [window_values(arms[0], lo, hi, key) for lo, hi in windows]
    out = []
    for rows in arms[1:]:
        diffs: list[list[float]] = [[] for _ in NAMES]
        for f, (lo, hi) in zip(first, windows):
            v = window_values(rows, lo, hi, key)
            if f is None or v is None:
                continue
            for i, (a, b) in enumerate(zip(v, f)):
                if math.isfinite(a) and math.isfinite(b):
                    diffs[i].append(abs(a - b))
        out.append([sum(d) / len(d) if d else math.nan for d in diffs])
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("metrics", nargs="+", type=Path, help="metrics.csv of each arm")
    ap.add_argument("--window", type=int, default=60, help="iterations per window (default 60)")
    ap.add_argument("--upto", type=int, help="last iteration, exclusive (default: the shortest arm's last + 1)")
    ap.add_argument("--distance", action="store_true", help="also print each arm's mean distance from the first")
    ap.add_argument("--steps-windows", type=int, help="N equal windows of env steps instead of iterations (arms of unequal batch)")
    ap.add_argument("--since", type=int, default=0, help="with --steps-windows: the branch iteration; rows up to it are dropped")
    args = ap.parse_args(argv)
    if args.window < 1:
        ap.error(f"--window must be >= 1, got {args.window}")
    if args.steps_windows is not None and args.steps_windows < 1:
        ap.error(f"--steps-windows must be >= 1, got {args.steps_windows}")
    arms = []
    for p in args.metrics:
        if not p.is_file():
            ap.error(f"no metrics file {p}")
        rows = load(p)
        if not rows:
            ap.error(f"{p} has no rows")
        arms.append(rows)
    head = " / ".join(NAMES)
    key = "iteration"
    if args.steps_windows is None:
        upto = args.upto if args.upto is not None else int(min(r[-1]["iteration"] for r in arms)) + 1
        print("| iterations | env steps, M | " + " | ".join(f"{p.parent.name}: {head}" for p in args.metrics) + " |")
        print("|---|---:|" + "---|" * len(arms))
        windows = [(lo, min(lo + args.window, upto)) for lo in range(0, upto, args.window)]
        for lo, hi in windows:
            ends = [r["env_steps"] for rows in arms for r in rows if r["iteration"] == hi - 1]
            steps = f"{ends[0] / 1e6:.2f}" if ends else "-"
            print(f"| {lo}-{hi - 1} | {steps} | " + " | ".join(window_cell(rows, lo, hi) for rows in arms) + " |")
    else:
        key = "env_steps"
        at = [r["env_steps"] for r in arms[0] if r["iteration"] == args.since]
        if args.since and not at:
            ap.error(f"{args.metrics[0]} has no row at iteration {args.since}")
        base = at[0] if at else 0.0
        arms = [[r for r in rows if r["iteration"] > args.since] for rows in arms]
        for p, rows in zip(args.metrics, arms):
            if not rows:
                ap.error(f"{p} has no rows past iteration {args.since}")
        end = min(rows[-1]["env_steps"] for rows in arms)
        width = (end - base) / args.steps_windows
        windows = [(base + i * width, base + (i + 1) * width) for i in range(args.steps_windows)]
        print("| env steps, M | last iteration per arm | " + " | ".join(f"{p.parent.name}: {head}" for p in args.metrics) + " |")
        print("|---|---|" + "---|" * len(arms))
        for lo, hi in windows:
            lasts = [max((r["iteration"] for r in rows if in_window(r, lo, hi, key)), default=math.nan) for rows in arms]
            its = " / ".join("-" if math.isnan(i) else str(int(i)) for i in lasts)
            cells = " | ".join(window_cell(rows, lo, hi, key) for rows in arms)
            print(f"| {lo / 1e6:.2f}-{hi / 1e6:.2f} | {its} | {cells} |")
    if args.distance and len(arms) > 1:
        print(f"\nMean over the windows of |arm - {args.metrics[0].parent.name}|:\n")
        print("| arm | " + " | ".join(NAMES) + " |")
        print("|---|" + "---:|" * len(NAMES))
        for p, d in zip(args.metrics[1:], distances(arms, windows, key)):
            print(f"| {p.parent.name} | " + " | ".join(f"{x:.3f}" for x in d) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
