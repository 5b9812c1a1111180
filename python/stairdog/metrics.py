"""Per-iteration training metrics, in fixed namespaces (`perf/`, `episode/`, `reward/`,
`curriculum/`, `losses/`).

The env reports, at every step, the means over the episodes that ended in that step and how many
did (`info["episode"]["count"]`). An iteration's value of such a metric is the mean over all the
episodes that ended during its rollout (means weighted by their counts); NaN, written as an empty
CSV cell, when none ended.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import torch

BASE_COLUMNS = [
    "iteration",
    "env_steps",
    "wall_s",
    "perf/env_steps_per_s",
    "perf/collect_steps_per_s",
    "perf/collect_s",
    "perf/learn_s",
    "episode/return",
    "episode/step_reward",
    "episode/count",
    "episode/length_s",
    "episode/success",
    "episode/fall",
    "episode/timeout",
]
"""CSV columns before the reward terms."""
TAIL_COLUMNS = [
    "curriculum/mean_level",
    "losses/value",
    "losses/surrogate",
    "losses/entropy",
    "losses/learning_rate",
    "losses/action_std",
    "perf/non_finite_resets",
]
"""CSV columns after the reward terms."""
FALL_CAUSE_COLUMNS = [
    "episode/fall_base",
    "episode/fall_head",
    "episode/fall_tilt",
    "episode/fall_wall",
    "episode/fall_off_path",
]
"""Shares of the ended episodes that fell with the trunk or the head on the terrain, or tilted
past the limit (one fall can have several causes), that fell touching a wall, and that ended
farther than `task.off_path_fall_m` from the centerline (0 when that is off). Last in the
header, so that runs begun before they existed resume with empty cells in their old rows."""


LEVEL_COUNTS = ("ended", "success", "fall")
"""The env's per-level episode counts (`info["curriculum/<what>_by_level"]`)."""


def level_columns(num_levels: int) -> list[str]:
    """Per-level columns: episodes that ended on each level during the rollout, and the fractions
    of them that reached the goal and that fell (empty when none ended there)."""
    return [f"curriculum/{what}_level_{level}" for what in LEVEL_COUNTS for level in range(num_levels)]


def csv_columns(reward_terms: list[str], num_levels: int = 0) -> list[str]:
    """The metrics.csv header for an env with these reward terms and curriculum levels."""
    return BASE_COLUMNS + [f"reward/{t}" for t in reward_terms] + TAIL_COLUMNS + level_columns(num_levels) + FALL_CAUSE_COLUMNS


class RolloutStats:
    """Accumulates one rollout's step results into episode and curriculum metrics."""

    def __init__(self, num_envs: int, device: torch.device) -> None:
        """Running per-env returns persist across rollouts; the rest is reset by `start()`."""
        self.episode_return = torch.zeros(num_envs, device=device)
        self._ended_return = torch.zeros((), device=device)
        self._ended = torch.zeros((), device=device)
        self._step_reward = torch.zeros((), device=device)
        self.start()

    def start(self) -> None:
        """Begin a new rollout."""
        self._ended_return.zero_()
        self._ended.zero_()
        self._step_reward.zero_()
        self._steps = 0
        self._sums: dict[str, float] = {}
        self._count = 0
        self._by_level: dict[str, np.ndarray] = {}
        self._last_info: dict[str, Any] = {}

    def add_step(self, rewards: torch.Tensor, dones: torch.Tensor, info: dict[str, Any]) -> None:
        """Fold in one env step (`rewards`, `dones` `[N]` on the training device)."""
        # Returns stay on the device; they are read once per iteration in `finish()`.
        self.episode_return += rewards
        self._step_reward += rewards.mean()
        self._ended_return += (self.episode_return * dones).sum()
        self._ended += dones.sum()
        self.episode_return.masked_fill_(dones, 0.0)
        self._steps += 1
        episode = info.get("episode", {})
        count = int(episode.get("count", 0))
        if count > 0:
            for key, value in episode.items():
                if key != "count":
                    self._sums[key] = self._sums.get(key, 0.0) + float(value) * count
            self._count += count
            for what in LEVEL_COUNTS:
                counts = np.asarray(info[f"curriculum/{what}_by_level"], dtype=np.int64)
                self._by_level[what] = self._by_level.get(what, 0) + counts
        self._last_info = info

    def finish(self) -> dict[str, float]:
        """The rollout's metrics: episode means, step reward, curriculum state at its last step."""
        ended = float(self._ended.item())
        out: dict[str, float] = {
            "episode/return": float(self._ended_return.item()) / ended if ended > 0 else math.nan,
            "episode/step_reward": float(self._step_reward.item()) / max(self._steps, 1),
            "episode/count": float(self._count),
        }
        for key, total in self._sums.items():
            out[key] = total / self._count
        info = self._last_info
        out["curriculum/mean_level"] = float(info.get("curriculum/mean_level", math.nan))
        if "non_finite_resets" in info:
            out["perf/non_finite_resets"] = float(info["non_finite_resets"])
        hist = info.get("curriculum/level_hist")
        if hist is not None:
            hist = [float(h) for h in hist]
            total = sum(hist) or 1.0
            for level, n in enumerate(hist):
                out[f"curriculum/level_{level}"] = n / total
        if self._by_level:
            ended = self._by_level["ended"]
            for level, n in enumerate(ended):
                out[f"curriculum/ended_level_{level}"] = float(n)
                for what in ("success", "fall"):
                    out[f"curriculum/{what}_level_{level}"] = self._by_level[what][level] / n if n > 0 else math.nan
        return out


def _finite(v: Any) -> bool:
    return isinstance(v, (int, float)) and not (isinstance(v, float) and math.isnan(v))


def merge_rows(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """One metrics row from several: the rows of one iteration's data-parallel ranks, or a window
    of a run's iterations. Episode means are weighted by the episodes each row ended, per-level
    rates by the episodes ended on that level, counts summed, the step reward and mean level
    averaged; everything else (losses, times) is the first row's."""
    out = dict(rows[0])
    counts = [float(r.get("episode/count", 0.0) or 0.0) for r in rows]
    total = sum(counts)
    out["episode/count"] = total
    for key in rows[0]:
        if key.startswith(("episode/", "reward/")) and key not in ("episode/count", "episode/step_reward"):
            num = sum(c * r[key] for c, r in zip(counts, rows) if c > 0 and _finite(r.get(key)))
            den = sum(c for c, r in zip(counts, rows) if c > 0 and _finite(r.get(key)))
            out[key] = num / den if den > 0 else math.nan
    for key in ("episode/step_reward", "curriculum/mean_level"):
        vals = [r[key] for r in rows if _finite(r.get(key))]
        out[key] = sum(vals) / len(vals) if vals else math.nan
    levels = sorted({int(k.rsplit("_", 1)[1]) for r in rows for k in r if k.startswith("curriculum/ended_level_")})
    for lv in levels:
        ended = [float(r.get(f"curriculum/ended_level_{lv}", 0.0) or 0.0) for r in rows]
        out[f"curriculum/ended_level_{lv}"] = sum(ended)
        for what in ("success", "fall"):
            key = f"curriculum/{what}_level_{lv}"
            num = sum(n * r[key] for n, r in zip(ended, rows) if n > 0 and _finite(r.get(key)))
            den = sum(n for n, r in zip(ended, rows) if n > 0 and _finite(r.get(key)))
            out[key] = num / den if den > 0 else math.nan
    if any("perf/non_finite_resets" in r for r in rows):
        out["perf/non_finite_resets"] = sum(float(r.get("perf/non_finite_resets", 0.0)) for r in rows)
    return out
