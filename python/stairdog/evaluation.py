"""The paper's evaluation protocol from Python: `stairdog.evaluate(...)`, the `eval` binary's
numbers for one policy without leaving Python.

    from stairdog.evaluation import evaluate
    res = evaluate("policies/stage2_straight.onnx", terrain="straight", levels="1-3", episodes=50)
    print(res.table)                          # the Markdown table `eval` prints
    res.cells[0]["metrics"]["success_rate"]   # one dict per (terrain, level)

`policy` is an ONNX file with its card (`python -m stairdog.export`), a training checkpoint
(`.pt`) or run folder, or a `torch.nn.Module` that maps the env's flat observations
`[batch, obs_dim]` (raw, as `VecEnv` returns them) to actions `[batch, 12]`; the last two are
exported to a temporary ONNX file first (a module with the card of the env config it is evaluated
under: `config`, default the `eval` task's). Same seed, same episodes as
`cargo run --release --bin eval -- --policy ...`.
"""

from __future__ import annotations

import json
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from stairdog.config import ConfigError

if TYPE_CHECKING:
    import torch

ALL_TERRAINS = "straight,lshaped,spiral"


@dataclass
class EvalResult:
    """What an evaluation produced."""

    table: str
    """The Markdown table (`eval`'s)."""
    cells: list[dict[str, Any]] = field(default_factory=list)
    """One dict per (terrain, level): policy, terrain, level, riser_m, metrics (success_rate with
    its 95 % interval, the other five, falls, time-outs), env_steps, wall_s, ..."""

    def success(self, terrain: str, level: int) -> float:
        """The success rate of one cell."""
        for c in self.cells:
            if c["terrain"] == terrain and int(c["level"]) == level:
                return float(c["metrics"]["success_rate"])
        raise KeyError(f"no cell {terrain} level {level}")


def parse_levels(levels: str | int | list[int]) -> list[int]:
    """`"1-6"`, `"2-4,6"`, `3` or `[1, 3]` -> sorted distinct levels (a string is read by the
    Rust parser that `eval --levels` uses)."""
    from stairdog import _native

    if isinstance(levels, int):
        return [levels]
    if isinstance(levels, (list, tuple)):
        return sorted({int(v) for v in levels})
    try:
        return list(_native.parse_levels(str(levels)))
    except ValueError as e:
        raise ConfigError(str(e)) from None


def evaluate(
    policy: str | os.PathLike[str] | torch.nn.Module,
    terrain: str | list[str] = ALL_TERRAINS,
    levels: str | int | list[int] = "1-6",
    episodes: int = 300,
    seed: int = 0,
    threads: int = 0,
    episode_s: float = 20.0,
    config: str | os.PathLike[str] | None = None,
    overrides: dict[str, Any] | None = None,
    out: str | os.PathLike[str] | None = None,
    record: int = 0,
) -> EvalResult:
    """Evaluate one policy with the paper's protocol (see the module doc); `overrides` are env
    config keys, as `eval --set` takes them."""
    from stairdog import _native
    from stairdog.config import _toml_value
    from stairdog.tasks import resolve_task

    terrains = terrain.split(",") if isinstance(terrain, str) else list(terrain)
    sets = [f"{k}={_toml_value(v)}" for k, v in (overrides or {}).items()]
    cfg = str(resolve_task(config)) if config is not None else None
    with tempfile.TemporaryDirectory(prefix="stairdog-eval-") as tmp:
        onnx = Path(tmp) / "policy.onnx"
        if _is_module(policy):
            # A module has no training config of its own: it is evaluated under `config`, else
            # the `eval` task's, and its card is that env's.
            cfg = cfg if cfg is not None else str(resolve_task("Stairdog-Eval-v0"))
            _export_module(policy, cfg, onnx)  # type: ignore[arg-type]
            src = onnx
        else:
            src = Path(policy)  # type: ignore[arg-type]
            if src.suffix != ".onnx":
                from stairdog.export import export_onnx

                export_onnx(src, onnx, verify=False)
                src = onnx
        table, cells = _native.evaluate(
            str(src),
            [t.strip() for t in terrains],
            parse_levels(levels),
            episodes=episodes,
            seed=seed,
            threads=threads,
            episode_s=episode_s,
            config=cfg,
            sets=sets,
            out=None if out is None else str(out),
            record=record,
        )
    return EvalResult(table=table, cells=json.loads(cells))


def _is_module(policy: Any) -> bool:
    import sys

    torch = sys.modules.get("torch")  # a module can only exist if torch was imported
    return torch is not None and isinstance(policy, torch.nn.Module)


def _export_module(policy: torch.nn.Module, config: str, out: Path) -> None:
    """`policy` as ONNX with the card of the env config it will be evaluated under."""
    from stairdog import _native
    from stairdog.export import module_card, write_onnx
    from stairdog.runner import env_facts

    env = _native.VecEnv(config, 1, seed=0, threads=1)
    card = module_card(env_facts(env), out.name, f"<torch module {type(policy).__name__}>")
    was_training = policy.training
    policy.eval()
    try:
        write_onnx(policy, card, out, verify=False)
    finally:
        policy.train(was_training)
