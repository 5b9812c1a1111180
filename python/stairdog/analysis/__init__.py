"""Figures and replays from `eval` results.

- `python -m stairdog.analysis RESULTS_DIR --out figures/`: the paper's Figs. 2-7 (level vs each
  metric, one line per stair type) from `metrics.csv`, and Fig. 9 (stage-1 vs stage-2 success)
  from `stages.csv` (written by `eval --compare-stages`).
- `python -m stairdog.analysis.replay FILE.mcap --out traj.png`: one recorded episode, top view
  over the terrain and time series of base height, speed and power.

Needs the `analysis` extra (matplotlib, mcap, mcap-protobuf-support, protobuf).
"""

from __future__ import annotations

from stairdog.analysis.results import read_metrics, read_stages

__all__ = ["read_metrics", "read_stages"]
