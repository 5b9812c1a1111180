"""Training curves of A/B arms side by side at equal iterations (docs/training.md, Log).

    python tools/ab_curves.py runs/a/metrics.csv runs/b/metrics.csv --window 60 [--upto 400]

Prints a Markdown table: per window of iterations and per arm, the mean curriculum level, and
the goal, fall, tilt-fall and wall-touching-fall fractions of the episodes that ended in the window (weighted by
`episode/count`, so a window with many short episodes is not averaged as one with few). Arms
must share the batch (env steps per iteration); the table says where one arm has no rows yet.
"""

from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path


def load(path: Path) -> list[dict[str, float]]:
    """Rows of a trainer's `metrics.csv` as floats (empty cells as NaN)."""
    with path.open(newline="") as f:
        return [{k: float(v) if v not in ("", None) else float("nan") for k, v in r.items()} for r in csv.DictReader(f)]


def window_stats(rows: list[dict[str, float]], lo: int, hi: int) -> dict[str, float] | None:
    """Episode-weighted goal, fall and tilt-fall fractions and the mean level over iterations [lo, hi)."""
    sel = [r for r in rows if lo <= r["iteration"] < hi]
    if not sel:
        return None
    def frac(key: str) -> float:
        # Rows logged before a column existed (NaN) count in neither the sum nor the episodes.
        have = [r for r in sel if r["episode/count"] > 0 and r.get(key, float("nan")) == r.get(key, float("nan"))]
        n = sum(r["episode/count"] for r in have)
        return sum(r[key] * r["episode/count"] for r in have) / n if n else float("nan")

    return {
        "level": sum(r["curriculum/mean_level"] for r in sel) / len(sel),
        "goal": frac("episode/success"),
        "fall": frac("episode/fall"),
        "tilt": frac("episode/fall_tilt"),
        "wall": frac("episode/fall_wall"),
        "steps": sel[-1]["env_steps"],
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("metrics", nargs="+", type=Path, help="metrics.csv of each arm")
    ap.add_argument("--window", type=int, default=60, help="iterations per window (default 60)")
    ap.add_argument("--upto", type=int, help="last iteration (default: the shortest arm's last)")
    args = ap.parse_args(argv)
    if args.window < 1:
        ap.error(f"--window must be >= 1, got {args.window}")
    arms = []
    for p in args.metrics:
        if not p.is_file():
            ap.error(f"no metrics file {p}")
        rows = load(p)
        if not rows:
            ap.error(f"{p} has no rows")
        arms.append(rows)
    upto = args.upto if args.upto is not None else int(min(r[-1]["iteration"] for r in arms)) + 1
    names = [p.parent.name for p in args.metrics]
    print("| iterations | env steps, M | " + " | ".join(f"{n}: level / goal / fall / tilt / wall" for n in names) + " |")
    print("|---|---:|" + "---|" * len(arms))
    for lo in range(0, upto, args.window):
        hi = min(lo + args.window, upto)
        stats = [window_stats(rows, lo, hi) for rows in arms]
        steps = next((s["steps"] for s in stats if s), float("nan"))
        cells = ["-" if s is None else f"{s['level']:.2f} / {s['goal']:.2f} / {s['fall']:.2f} / {s['tilt']:.2f} / {s['wall']:.2f}" for s in stats]
        print(f"| {lo}-{hi - 1} | {steps / 1e6:.2f} | " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
