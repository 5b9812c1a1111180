"""Reading `metrics.csv` and `stages.csv` as written by `eval` (columns in docs/evaluation.md)."""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

METRIC_COLUMNS = [
    "terrain", "level", "riser_m", "episodes", "success_rate", "success_ci_low", "success_ci_high",
    "mean_lin_vel_mps", "climb_rate_mps", "pos_error_m", "heading_error_rad", "mean_power_w", "falls", "timeouts",
]
"""Columns of `metrics.csv`, in order."""

_INT_COLUMNS = {"level", "episodes", "falls", "timeouts", "stage"}
_STR_COLUMNS = {"terrain", "policy"}


class ResultsError(ValueError):
    """A results file is missing, or lacks columns."""


@dataclass(frozen=True)
class Row:
    """One (stair type, level) row; `values` holds every numeric column (NaN where undefined)."""

    terrain: str
    level: int
    values: dict[str, float]
    policy: str = ""
    stage: int = 0

    def __getitem__(self, column: str) -> float:
        return self.values[column]


def _read(path: Path, required: list[str]) -> list[Row]:
    if not path.is_file():
        raise ResultsError(f"{path} does not exist")
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        missing = [c for c in required if c not in (reader.fieldnames or [])]
        if missing:
            raise ResultsError(f"{path} lacks columns {missing}")
        rows = []
        for line, rec in enumerate(reader, start=2):
            try:
                values = {k: float(v) for k, v in rec.items() if k not in _STR_COLUMNS}
                rows.append(
                    Row(
                        terrain=rec["terrain"],
                        level=int(rec["level"]),
                        values=values,
                        policy=rec.get("policy", ""),
                        stage=int(rec.get("stage") or 0),
                    )
                )
            except (TypeError, ValueError) as e:
                raise ResultsError(f"{path}:{line}: {e}") from None
    return rows


def read_metrics(path: str | Path) -> list[Row]:
    """Rows of a `metrics.csv` (a file, or a results folder holding one)."""
    path = Path(path)
    return _read(path / "metrics.csv" if path.is_dir() else path, METRIC_COLUMNS)


def read_stages(path: str | Path) -> list[Row]:
    """Rows of a `stages.csv` (a file, or a results folder holding one)."""
    path = Path(path)
    return _read(path / "stages.csv" if path.is_dir() else path, ["policy", "stage", *METRIC_COLUMNS])


def is_defined(x: float) -> bool:
    """False for the NaN that marks an undefined metric (e.g. velocity with no success)."""
    return not math.isnan(x)
