"""One policy under two physics settings: its own (the training config in its card) and the 5 ms
x 4 explicit reference, on the same cells, episodes and seed (issue 15's 10 ms decision).

    .venv/bin/python tools/eval_physics.py POLICY(.onnx|.pt|run folder) [--terrain pyramid]
        [--levels 1-4] [--episodes 100] [--seed 0] [--out DIR]

Prints a Markdown table: success under each physics with its 95 % interval, and whether the
reference result lies inside the training-physics interval.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from stairdog.evaluation import evaluate

REFERENCE = {"sim.dt_s": 0.005, "sim.decimation": 4, "sim.pd_mode": "explicit", "sim.pgs_iterations": 1}
"""The 5 ms x 4 explicit-PD, 1 PGS iteration physics of configs/stage1_pyramid.toml."""


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("policy")
    ap.add_argument("--terrain", default="pyramid")
    ap.add_argument("--levels", default="1-4")
    ap.add_argument("--episodes", type=int, default=100)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--out", help="folder for both results (own/, reference/) and table.md")
    args = ap.parse_args(argv)
    runs = {}
    for name, sets in [("own", {}), ("reference", REFERENCE)]:
        out = str(Path(args.out) / name) if args.out else None
        runs[name] = evaluate(
            args.policy, terrain=args.terrain, levels=args.levels, episodes=args.episodes, seed=args.seed,
            threads=args.threads, overrides=sets, out=out,
        )
    lines = [
        f"{args.policy}: {args.episodes} episodes a cell, seed {args.seed}; own = the card's training physics, "
        f"reference = {json.dumps(REFERENCE)}",
        "",
        "| stair type | level | own physics | reference physics | reference inside own 95 % interval |",
        "|---|---:|---:|---:|---|",
    ]
    for own, ref in zip(runs["own"].cells, runs["reference"].cells):
        mo, mr = own["metrics"], ref["metrics"]
        inside = mo["success_ci_low"] <= mr["success_rate"] <= mo["success_ci_high"]

        def cell(m: dict) -> str:
            return f"{100 * m['success_rate']:.1f} [{100 * m['success_ci_low']:.1f}, {100 * m['success_ci_high']:.1f}]"

        lines.append(f"| {own['terrain']} | {own['level']} | {cell(mo)} | {cell(mr)} | {'yes' if inside else '**no**'} |")
    table = "\n".join(lines) + "\n"
    if args.out:
        (Path(args.out) / "table.md").write_text(table)
    print(table)
    return 0


if __name__ == "__main__":
    sys.exit(main())
