"""`python -m stairdog.analysis RESULTS_DIR --out figures/`: the paper's figures from `eval` results.

Draws Figs. 2-7 from `RESULTS_DIR/metrics.csv` and Fig. 9 from `RESULTS_DIR/stages.csv`
(`eval --compare-stages`), whichever exist. Exit codes: 0 figures written; 2 no usable results.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from stairdog.analysis.figures import plot_level_figures, plot_stage_comparison
from stairdog.analysis.results import ResultsError, read_metrics, read_stages


def main(argv: list[str] | None = None) -> int:
    """Run the command; returns the exit code."""
    p = argparse.ArgumentParser(prog="python -m stairdog.analysis", description=__doc__.split("\n")[0])
    p.add_argument("results", type=Path, help="folder written by `eval --out` (metrics.csv and/or stages.csv)")
    p.add_argument("--out", type=Path, default=Path("figures"), help="folder for the PNG files (default figures/)")
    args = p.parse_args(sys.argv[1:] if argv is None else argv)
    metrics, stages = args.results / "metrics.csv", args.results / "stages.csv"
    if not metrics.is_file() and not stages.is_file():
        print(f"error: {args.results} has neither metrics.csv nor stages.csv (run `cargo run --release --bin eval -- --out {args.results}`)", file=sys.stderr)
        return 2
    written = []
    try:
        if metrics.is_file():
            written += plot_level_figures(read_metrics(metrics), args.out)
        if stages.is_file():
            written.append(plot_stage_comparison(read_stages(stages), args.out))
    except (ResultsError, ValueError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    for w in written:
        print(f"wrote {w}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
