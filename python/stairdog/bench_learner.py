"""Where a training iteration's time goes, and what the learner's speed-ups buy.

    python -m stairdog.bench_learner [--config policies/stage1_pyramid/cpu_stage1.toml ...]
                                     [--num-envs 256] [--threads 2] [--device cpu|cuda]
                                     [--iterations 3] [--warmup 1] [--variants all|ours|both]
                                     [--json]

Each variant builds the env and the trainer from the config (its seed) and runs `--warmup`
untimed, then `--iterations` timed iterations of `python -m stairdog.train`'s own loop
(`Trainer.run_iteration`: a rollout of `num_steps_per_env` steps, then one PPO update, timed as
`perf/collect_s` and `perf/learn_s` in metrics.csv). It prints their medians and the end-to-end
env steps/s. The variants:
rsl_rl's models as they are, then the shared encoder reused between actor and critic
(`ReusingCNN`), the channels-last encoder layout, both (the trainer of 2026-12-17: the fixed
baseline), and both with the encoder under bfloat16 autocast. With `--config` given more than
once, every variant runs on every config in turn (e.g. the physics settings of two configs,
`--variants both`), the first config's first variant the baseline.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from dataclasses import asdict, dataclass

import torch

VARIANTS = {
    "rsl_rl": {"reuse_encoder": False, "channels_last": False, "encoder_bf16": False},
    "reuse": {"reuse_encoder": True, "channels_last": False, "encoder_bf16": False},
    "channels_last": {"reuse_encoder": False, "channels_last": True, "encoder_bf16": False},
    "both": {"reuse_encoder": True, "channels_last": True, "encoder_bf16": False},
    "bf16": {"reuse_encoder": True, "channels_last": True, "encoder_bf16": True},
}
"""Name -> `build_algorithm` keyword arguments. `both` is the trainer of 2026-12-17 (float32),
the fixed baseline later levers are measured against; `bf16` adds the bfloat16 encoder, which
training turns on by itself only on CPUs with native bfloat16 (`ppo.encoder_bf16 = "auto"`)."""
BASELINE = "both"


@dataclass
class VariantRun:
    """One variant's medians over the timed iterations."""

    variant: str
    config: str
    rollout_s: float
    update_s: float
    env_steps_per_s: float


def run_variant(name: str, config: str, num_envs: int, threads: int, device: str, iterations: int, warmup: int) -> VariantRun:
    """Time `iterations` iterations of the trainer's own loop for one variant (after `warmup`)."""
    from stairdog import VecEnv
    from stairdog.config import load_config
    from stairdog.metrics import RolloutStats
    from stairdog.runner import Trainer
    from stairdog.runs import GracefulInterrupt

    cfg = load_config(config)
    env = VecEnv(str(cfg.path), num_envs, seed=0, threads=threads)
    trainer = Trainer(env, cfg.ppo, cfg.runner, device, algorithm_options=VARIANTS[name])
    trainer.alg.train_mode()
    stats = RolloutStats(num_envs, trainer.device)
    obs = trainer.venv.get_observations()
    rollouts: list[float] = []
    updates: list[float] = []
    with GracefulInterrupt() as stop:
        for i in range(warmup + iterations):
            obs, row = trainer.run_iteration(obs, stats, stop)
            if i >= warmup:
                rollouts.append(row["perf/collect_s"])
                updates.append(row["perf/learn_s"])
    r, u = statistics.median(rollouts), statistics.median(updates)
    return VariantRun(name, config, r, u, cfg.runner.num_steps_per_env * num_envs / (r + u))


def format_table(runs: list[VariantRun], args: argparse.Namespace) -> str:
    """A markdown table, the first run as the baseline of the speed-up column."""
    base = runs[0].env_steps_per_s
    configs = list(dict.fromkeys(r.config for r in runs))  # in run order
    lines = [
        f"{args.num_envs} envs, {args.threads} env threads, {torch.get_num_threads()} torch threads, {args.device}, "
        f"{', '.join(configs)}; medians of {args.iterations} iterations",
        "",
        f"| variant | config | rollout s | update s | env steps/s end to end | vs first | vs {BASELINE} |",
        "|---|---|---:|---:|---:|---:|---:|",
    ]
    fixed = {r.config: r.env_steps_per_s for r in runs if r.variant == BASELINE}
    for run in runs:
        f = fixed.get(run.config)
        vs_fixed = f"{run.env_steps_per_s / f:.2f}x" if f else ""
        lines.append(
            f"| {run.variant} | {run.config} | {run.rollout_s:.2f} | {run.update_s:.2f} | {run.env_steps_per_s:.0f} | "
            f"{run.env_steps_per_s / base:.2f}x | {vs_fixed} |"
        )
    return "\n".join(lines)


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog="python -m stairdog.bench_learner", description=__doc__.split("\n\n")[0])
    p.add_argument(
        "--config", action="append", help="training config (TOML); repeat to compare configs "
        "(default policies/stage1_pyramid/cpu_stage1.toml)",
    )
    p.add_argument("--num-envs", type=int, default=256, help="number of envs (default 256)")
    p.add_argument("--threads", type=int, default=2, help="env threads (default 2)")
    p.add_argument("--torch-threads", type=int, default=0, help="torch CPU threads (default: torch's choice)")
    p.add_argument("--device", default="cpu", help="torch device of the learner (default cpu)")
    p.add_argument("--iterations", type=int, default=3, help="timed iterations per variant (default 3)")
    p.add_argument("--warmup", type=int, default=1, help="untimed iterations first (default 1)")
    p.add_argument(
        "--variants", choices=("all", "ours", "both"), default="all",
        help="all five, or rsl_rl, both and bf16, or only both (today's trainer)",
    )
    p.add_argument("--json", action="store_true", help="print one JSON list instead of the table")
    args = p.parse_args(argv)
    args.config = args.config or ["policies/stage1_pyramid/cpu_stage1.toml"]
    if args.num_envs < 1 or args.iterations < 1 or args.warmup < 0 or args.threads < 0:
        p.error("--num-envs and --iterations must be >= 1, --warmup and --threads >= 0")
    return args


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    if args.torch_threads > 0:
        torch.set_num_threads(args.torch_threads)
    names = {"all": list(VARIANTS), "ours": ["rsl_rl", "both", "bf16"], "both": ["both"]}[args.variants]
    runs = [
        run_variant(n, c, args.num_envs, args.threads, args.device, args.iterations, args.warmup)
        for c in args.config
        for n in names
    ]
    print(json.dumps([asdict(r) for r in runs]) if args.json else format_table(runs, args))
    return 0


if __name__ == "__main__":
    sys.exit(main())
