"""`python -m stairdog.analysis.failures FILE.mcap...`: how the recorded episodes failed.

Sorts every episode of `eval --record K` recordings into one mode and prints a table per
recording (one stair type and level), so a cell's failures read as "short-cuts" or "near
misses" instead of a bare count of falls and time-outs:

- `success`: reached the goal pose.
- `short-cut fall` / `short-cut time-out`: the base went more than `--off-path-m` (default
  1.0 m, more than half of every test stair's width) from the centerline in the horizontal
  plane at some control step (the recording's `centerline_distance_m`): the robot left the stairs, e.g. across the open floor beside an L's first
  flight towards a goal on its second flight (the short-cut the paper describes).
- `fall on the stairs`: any other fall.
- `near-miss time-out`: timed out within `--near-m` (default 1.0 m) of the goal, standing still
  (mean speed under `--still-mps`, default 0.1 m/s, over the last second).
- `time-out`: any other time-out.
- `other`: any other end (a non-finite physics state).

`--csv FILE` writes one row per episode (the mode and what it was decided from). Exit codes: 0
written; 2 unreadable file.
"""

from __future__ import annotations

import argparse
import csv
import sys
from collections import Counter
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from stairdog.analysis.mcap_read import Episode, check_crcs, read_episodes

MODES = ["success", "short-cut fall", "fall on the stairs", "short-cut time-out", "near-miss time-out", "time-out", "other"]
"""Every mode, in table order."""


@dataclass(frozen=True)
class Rules:
    """Thresholds of the modes."""

    off_path_m: float = 1.0
    """Horizontal distance from the centerline beyond which the robot has left the stairs, m."""
    near_m: float = 1.0
    """A time-out this close to the goal (at its end) is a near miss if the robot stood still, m."""
    still_mps: float = 0.1
    """Mean speed over the last second under which the robot stood still, m/s."""


@dataclass(frozen=True)
class Verdict:
    """One episode's mode and the quantities it was decided from."""

    terrain: str
    level: int
    episode: int
    end_reason: str
    mode: str
    duration_s: float
    max_off_path_m: float
    end_goal_distance_m: float
    last_second_speed_mps: float
    max_speed_mps: float


def classify(ep: Episode, rules: Rules = Rules()) -> Verdict:
    """The mode of one recorded episode (see the module docstring).

    Distances and speeds come from the per-control-step `/eval/step` records: their
    `centerline_distance_m` is the terrain's own projection (`Centerline::project`, horizontal).
    The episode's last record is its end record (`done`), which carries the end reason and the
    final goal distance but no speed or centerline distance, so it is not a sample of either."""
    if not ep.steps:
        raise ValueError(f"episode {ep.index} has no /eval/step records")
    end = ep.steps[-1]
    reason = ep.end_reason or "unknown"
    samples = [s for s in ep.steps if not s.get("done")]
    off = np.array([s["centerline_distance_m"] for s in samples], dtype=float)
    speed = np.array([s["speed_mps"] for s in samples], dtype=float)
    t = np.array([s["t_s"] for s in samples], dtype=float)
    t_end = float(end["t_s"])
    last = speed[t >= t_end - 1.0]
    max_off = float(off.max()) if len(off) else 0.0
    last_speed = float(last.mean()) if len(last) else 0.0
    end_goal = float(end["goal_distance_m"])
    left = max_off > rules.off_path_m
    if ep.success:
        mode = "success"
    elif reason == "fall":
        mode = "short-cut fall" if left else "fall on the stairs"
    elif reason == "time_out":
        if left:
            mode = "short-cut time-out"
        elif end_goal < rules.near_m and last_speed < rules.still_mps:
            mode = "near-miss time-out"
        else:
            mode = "time-out"
    else:
        mode = "other"  # non-finite physics, or a reason this reader does not know
    return Verdict(
        terrain=ep.terrain,
        level=int(ep.level),
        episode=int(end.get("episode", ep.index)),
        end_reason=reason,
        mode=mode,
        duration_s=t_end,
        max_off_path_m=max_off,
        end_goal_distance_m=end_goal,
        last_second_speed_mps=last_speed,
        max_speed_mps=float(speed.max()) if len(speed) else 0.0,
    )


def table(verdicts: list[Verdict]) -> str:
    """Markdown: one row per (stair type, level), the count of each mode."""
    cells: dict[tuple[str, int], Counter] = {}
    for v in verdicts:
        cells.setdefault((v.terrain, v.level), Counter())[v.mode] += 1
    head = "| terrain | level | episodes | " + " | ".join(MODES) + " |"
    rule = "| --- | ---: | ---: | " + " | ".join("---:" for _ in MODES) + " |"
    rows = [
        f"| {terrain} | {level} | {sum(c.values())} | " + " | ".join(str(c[m]) for m in MODES) + " |"
        for (terrain, level), c in sorted(cells.items())
    ]
    return "\n".join([head, rule, *rows])


def main(argv: list[str] | None = None) -> int:
    """Run the command; returns the exit code."""
    p = argparse.ArgumentParser(prog="python -m stairdog.analysis.failures", description=__doc__.split("\n")[0])
    p.add_argument("recordings", type=Path, nargs="+", help="MCAP files from `eval --record K`")
    p.add_argument("--csv", type=Path, help="write one row per episode to this file")
    p.add_argument("--off-path-m", type=float, default=Rules.off_path_m, help="off-centerline distance that counts as leaving the stairs, m (default 1.0)")
    p.add_argument("--near-m", type=float, default=Rules.near_m, help="goal distance of a near-miss time-out, m (default 1.0)")
    p.add_argument("--still-mps", type=float, default=Rules.still_mps, help="speed under which the robot stood still, m/s (default 0.1)")
    args = p.parse_args(sys.argv[1:] if argv is None else argv)
    for name in ("off_path_m", "near_m", "still_mps"):
        if not getattr(args, name) > 0:
            p.error(f"--{name.replace('_', '-')} must be > 0")
    rules = Rules(off_path_m=args.off_path_m, near_m=args.near_m, still_mps=args.still_mps)
    verdicts: list[Verdict] = []
    for path in args.recordings:
        try:
            check_crcs(path)
            episodes = read_episodes(path)
        except Exception as e:  # noqa: BLE001 - any unreadable file is the same user error
            print(f"error: {path}: not a readable recording ({type(e).__name__}: {e})", file=sys.stderr)
            return 2
        verdicts += [classify(ep, rules) for ep in episodes if ep.steps]
    print(table(verdicts))
    if args.csv:
        args.csv.parent.mkdir(parents=True, exist_ok=True)
        tmp = args.csv.with_name(args.csv.name + ".tmp")
        with open(tmp, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(asdict(verdicts[0]).keys()) if verdicts else ["mode"])
            w.writeheader()
            w.writerows(asdict(v) for v in verdicts)
        tmp.replace(args.csv)
    return 0


if __name__ == "__main__":
    sys.exit(main())
