"""`python -m stairdog.train`: train a policy with PPO, or continue a run.

    python -m stairdog.train --config configs/stage1_pyramid.toml [--num-envs N] [--device cuda|cpu]
        [--max-iterations N] [--run-name NAME] [--runs-dir DIR] [--seed S] [--init-from CHECKPOINT]
        [--set KEY=VALUE ...]
    python -m stairdog.train --resume RUN [--num-envs N] [--device D] [--max-iterations N] [--threads T]

`--config` takes a file or a task name (`Stairdog-Pyramid-v0`, see stairdog.tasks); `--set
reward.weights.termination=-100 --set runner.num_envs=512` overrides any key of it, checked like
the file. A fresh run writes `runs/<name>/` (see stairdog.runs). `--init-from` starts a fresh run from
another run's policy (stage 2 from stage 1); `--resume` continues a run from its latest checkpoint
with the config saved in it, the command-line overrides above applied.

Data-parallel (`torchrun --standalone --nproc-per-node K -m stairdog.train ...`): K processes,
each with `runner.num_envs` envs, one PPO update over all of them (stairdog.distributed); rank 0
writes the run, counting every rank's env steps.

Exit codes: 0 done; 130 stopped by Ctrl-C after writing a checkpoint; 2 bad arguments, config,
run directory or checkpoint (the message names the file or key).
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
import time
from pathlib import Path
from typing import Any, Callable

import torch

from stairdog import distributed
from stairdog.config import ConfigError, RunnerCfg, load_config, resolved_config_text
from stairdog.runner import EXIT_INTERRUPTED, Trainer  # noqa: F401 (EXIT_INTERRUPTED is part of the CLI)
from stairdog.runs import CheckpointError, RunDir, RunError, atomic_write_text, load_checkpoint
from stairdog.tasks import overridden, parse_sets

EnvFactory = Callable[..., Any]
"""`make_env(config_path, num_envs, seed=..., threads=...)` -> an object with the VecEnv interface."""


def native_env(config: str, num_envs: int, seed: int = 0, threads: int = 0) -> Any:
    """The Rust env, `stairdog.VecEnv`."""
    from stairdog import VecEnv

    return VecEnv(config, num_envs, seed=seed, threads=threads)


def parse_args(argv: list[str]) -> argparse.Namespace:
    """Command-line arguments."""
    p = argparse.ArgumentParser(prog="python -m stairdog.train", description=__doc__.split("\n")[0])
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--config", help="TOML config (env tables + [ppo] + [runner]) or a task name")
    src.add_argument("--resume", metavar="RUN", help="continue this run (a folder, or a name under --runs-dir)")
    p.add_argument("--num-envs", type=int, help="override runner.num_envs")
    p.add_argument("--device", help="override runner.device: cpu, cuda, cuda:N or auto")
    p.add_argument("--max-iterations", type=int, help="override runner.max_iterations (total for the run)")
    p.add_argument("--init-from", metavar="CHECKPOINT", help="initialise the policy from a checkpoint or run folder")
    p.add_argument("--run-name", help="override runner.run_name")
    p.add_argument("--runs-dir", help="override runner.runs_dir")
    p.add_argument("--seed", type=int, help="override runner.seed")
    p.add_argument("--threads", type=int, help="override runner.threads (env worker threads; 0: all cores)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="override a config key (repeatable)")
    args = p.parse_args(argv)
    if args.resume and (args.init_from or args.run_name or args.set):
        p.error("--resume continues a run as it is; --init-from, --run-name and --set apply to new runs only")
    return args


def resolve_device(name: str) -> str:
    """`auto` becomes cuda when available, else cpu; others must be usable here."""
    if name == "auto":
        return "cuda" if torch.cuda.is_available() else "cpu"
    dev = torch.device(name)
    if dev.type == "cuda" and not torch.cuda.is_available():
        raise ConfigError(f"device {name!r} requested but CUDA is not available")
    return name


def env_seed(seed: int, iteration: int) -> int:
    """The env seed of a run at `iteration`: the configured seed for a fresh run; mixed with the
    iteration on resume, so a resumed run does not replay the episodes it started with."""
    if iteration == 0:
        return seed
    return (seed * 0x9E3779B97F4A7C15 + iteration * 0xBF58476D1CE4E5B9) % (1 << 63)


def _overrides(runner: RunnerCfg, args: argparse.Namespace) -> RunnerCfg:
    changes = {
        "num_envs": args.num_envs,
        "device": args.device,
        "max_iterations": args.max_iterations,
        "seed": args.seed,
        "threads": args.threads,
        "runs_dir": args.runs_dir,
        "init_from": args.init_from,
        "run_name": args.run_name,
    }
    return dataclasses.replace(runner, **{k: v for k, v in changes.items() if v is not None})


def main(
    argv: list[str] | None = None,
    make_env: EnvFactory | None = None,
    on_iteration: Callable[[Trainer], None] | None = None,
) -> int:
    """Run the command; returns the exit code. `make_env` and `on_iteration` are for tests."""
    argv = sys.argv[1:] if argv is None else list(argv)
    args = parse_args(argv)
    try:
        if args.resume:
            return _run(args, argv, make_env or native_env, on_iteration)
        with overridden(args.config, parse_sets(args.set)) as path:
            args.config = str(path)
            return _run(args, argv, make_env or native_env, on_iteration)
    except (ConfigError, CheckpointError, RunError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2


def _run(args: argparse.Namespace, argv: list[str], make_env: EnvFactory, on_iteration: Any) -> int:
    resume = None
    if args.resume:
        run = RunDir.find(args.resume, args.runs_dir or RunnerCfg().runs_dir)
        cfg = load_config(run.config)
        resume = load_checkpoint(run.latest)
        env_config = run.config
    else:
        cfg = load_config(args.config)
        env_config = cfg.path
    runner = _overrides(cfg.runner, args)
    if args.resume:
        runner = dataclasses.replace(runner, run_name=run.name)
    elif not runner.run_name:
        runner = dataclasses.replace(runner, run_name=f"{cfg.path.stem}-{time.strftime('%Y%m%d-%H%M%S')}")
    if runner.save_interval < 1 or runner.num_envs < 1 or runner.num_steps_per_env < 1:
        raise ConfigError("runner.save_interval, runner.num_envs and runner.num_steps_per_env must be >= 1")
    device = resolve_device(runner.device)
    dist = distributed.init(device)
    device = distributed.rank_device(device, dist)
    if dist is not None and not args.resume and (Path(runner.runs_dir) / runner.run_name).exists():
        # Checked on every rank, so that none is left waiting in a collective for rank 0.
        raise RunError(f"run directory {Path(runner.runs_dir) / runner.run_name} already exists")

    start_it = int(resume[1]["iteration"]) if resume else 0
    seed = distributed.rank_seed(env_seed(runner.seed, start_it), dist)
    try:
        env = make_env(str(env_config), runner.num_envs, seed=seed, threads=runner.threads)
    except ValueError as e:  # the env's config errors name the file and key
        raise ConfigError(str(e)) from None
    trainer = Trainer(env, cfg.ppo, runner, device, on_iteration=on_iteration, dist=dist)
    if resume:
        trainer.resume(*resume)
    elif runner.init_from:
        src = trainer.init_from(runner.init_from, critic=runner.init_critic)
        print(f"initialised from {src}")

    text = resolved_config_text(env.config_toml, cfg.ppo, runner)
    if dist is None or dist.main:
        # The run folder is made only once everything above worked, so a failed start leaves nothing.
        if not args.resume:
            run = RunDir.create(runner.runs_dir, runner.run_name)
        atomic_write_text(run.config, text)
        launcher = ["torchrun", f"--nproc-per-node={dist.world}", "-m"] if dist else ["python", "-m"]
        run.append_command([*launcher, "stairdog.train", *argv])
        trainer.attach(run, text)
        where = f"resuming {run.root} at iteration {start_it}" if resume else f"run {run.root}"
        ranks = f" x {dist.world} ranks" if dist else ""
        print(f"{where}: {runner.num_envs} envs{ranks} on {device}, pid {os.getpid()}")
    try:
        return trainer.train(runner.max_iterations)
    finally:
        if dist is not None:
            torch.distributed.destroy_process_group()


if __name__ == "__main__":
    sys.exit(main())
