"""The training loop: rollouts and PPO updates from rsl_rl, bookkeeping from stairdog.

Not rsl_rl's `OnPolicyRunner.learn`: it logs under its own names (`Loss/`, `Train/`), writes
checkpoints non-atomically, and has no place for Ctrl-C handling, the metrics CSV or a progress
bar. The calls into rsl_rl below (`act`, `process_env_step`, `compute_returns`, `update`, `save`,
`load`) are the ones it makes, in the same order.

Iterations are counted as completed ones: `model_<N>.pt` holds the weights after N updates, its
`iteration` is N, and the CSV row for the N-th update has `iteration = N`. Resuming from it runs
iteration N+1 next.
"""

from __future__ import annotations

import math
import time
from pathlib import Path
from typing import Any, Callable

import numpy as np
import torch
from rsl_rl.utils import check_nan

from stairdog import distributed
from stairdog.config import PpoCfg, RunnerCfg, table_dict
from stairdog.distributed import Dist
from stairdog.envs.rsl_adapter import RslEnvAdapter
from stairdog.metrics import RolloutStats, csv_columns, merge_rows
from stairdog.models import build_algorithm
from stairdog.runs import CheckpointError, CsvLog, GracefulInterrupt, RunDir, RunError, load_checkpoint, save_checkpoint

EXIT_INTERRUPTED = 130
"""Exit code after a Ctrl-C (checkpoint saved): 128 + SIGINT, as shells report it."""


def env_facts(env: Any) -> dict[str, Any]:
    """What export and evaluation need to know about the env, as plain types (checkpoint-safe)."""
    return {
        "obs_layout": [[str(n), int(o), int(s)] for n, o, s in env.obs_layout],
        "obs_dim": int(env.obs_dim),
        "proprio_dim": int(env.proprio_dim),
        "height_map_shape": [int(d) for d in env.height_map_shape],
        "action_dim": int(env.action_dim),
        "action_scale": float(env.action_scale),
        "default_joint_pos": [float(x) for x in env.default_joint_pos],
        "joint_names": [str(n) for n in env.joint_names],
        "step_dt": float(env.step_dt),
        "max_episode_length": int(env.max_episode_length),
        "reward_terms": [str(t) for t in env.reward_terms],
    }


def check_same_env(facts: dict[str, Any], payload: dict[str, Any], path: Path) -> None:
    """A checkpoint must come from an env with the same observation and action layout."""
    theirs = payload["env"]
    for key in ("obs_layout", "action_dim", "height_map_shape"):
        if theirs.get(key) != facts[key]:
            raise CheckpointError(f"{path} was trained with {key} = {theirs.get(key)}, this env has {facts[key]}")


class Trainer:
    """PPO on one env, writing into one run directory."""

    def __init__(
        self,
        env: Any,
        ppo: PpoCfg,
        runner: RunnerCfg,
        device: str,
        on_iteration: Callable[[Trainer], None] | None = None,
        algorithm_options: dict[str, Any] | None = None,
        dist: Dist | None = None,
    ) -> None:
        """Build the adapter and the algorithm; the run directory is attached later (`attach`).
        `algorithm_options`: extra `build_algorithm` arguments (the learner benchmark's variants).
        `dist`: this process's data-parallel rank (stairdog.distributed), None for one process."""
        self.env = env
        self.ppo, self.runner = ppo, runner
        self.device = torch.device(device)
        self.on_iteration = on_iteration
        self.dist = dist
        torch.manual_seed(runner.seed)
        self.venv = RslEnvAdapter(env, self.device)
        self.facts = env_facts(env)
        options = dict(algorithm_options or {})
        if dist is not None:
            options["multi_gpu"] = dist.multi_gpu_cfg()
        self.alg = build_algorithm(
            self.venv.get_observations(), self.venv, ppo, runner.num_steps_per_env, str(self.device), **options
        )
        if dist is not None:
            self.alg.broadcast_parameters()
        self.iteration = 0
        self.env_steps = 0
        self.wall_s = 0.0
        self.run: RunDir | None = None
        self.config_text = ""
        self._resumed = False

    def attach(self, run: RunDir, config_text: str) -> None:
        """Write into `run`; `config_text` is the resolved config stored in checkpoints."""
        self.run, self.config_text = run, config_text

    def init_from(self, arg: str | Path, critic: bool) -> Path:
        """Load a checkpoint's actor (with the shared encoder and obs normaliser) and optionally its
        critic; the run itself starts fresh (iteration 0, new optimizer)."""
        path, payload = load_checkpoint(arg, map_location=self.device)
        check_same_env(self.facts, payload, path)
        try:
            self.alg.actor.load_state_dict(payload["actor_state_dict"])
            if critic:
                self.alg.critic.load_state_dict(payload["critic_state_dict"])
        except RuntimeError as e:
            raise CheckpointError(f"{path}: weights do not fit this network ([ppo] differs?): {e}") from e
        return path

    def resume(self, path: Path, payload: dict[str, Any]) -> None:
        """Continue from a checkpoint of this run: weights, optimizer, counters, RNG."""
        check_same_env(self.facts, payload, path)
        try:
            self.alg.load(payload, None, strict=True)
        except (RuntimeError, ValueError, KeyError) as e:
            raise CheckpointError(f"{path}: cannot restore training state: {e}") from e
        self.iteration = int(payload["iteration"])
        self.env_steps = int(payload["env_steps"])
        self.wall_s = float(payload.get("wall_s", 0.0))
        rng = payload.get("rng", {})
        if "torch" in rng:
            torch.set_rng_state(rng["torch"].cpu())
        if "cuda" in rng and torch.cuda.is_available() and len(rng["cuda"]) == torch.cuda.device_count():
            torch.cuda.set_rng_state_all([s.cpu() for s in rng["cuda"]])
        self._restore_levels(payload.get("curriculum_levels"))
        self._resumed = True

    def _restore_levels(self, levels: list[int] | None) -> None:
        """Put every env back on its checkpointed curriculum level, where the env allows it (a
        data-parallel checkpoint holds every rank's levels, rank after rank). A run continued with
        another number of envs (a bigger machine, say) gives env j the level of checkpointed env
        j mod n: a multiple of the old count repeats the old level distribution exactly."""
        if levels is None:
            return
        world = self.dist.world if self.dist is not None else 1
        if world > 1 and len(levels) == self.venv.num_envs * world:
            n = self.venv.num_envs
            levels = levels[self.dist.rank * n : (self.dist.rank + 1) * n]
        if not hasattr(self.env, "set_levels"):
            print("note: the env has no set_levels(); the curriculum restarts from its initial levels")
        elif len(levels) == 0:
            print("note: the checkpoint has no curriculum levels; the curriculum restarts from its initial levels")
        else:
            if len(levels) != self.venv.num_envs:
                print(
                    f"note: the checkpoint has levels for {len(levels)} envs, this run has {self.venv.num_envs}; "
                    f"env j continues at the level of checkpointed env j mod {len(levels)}"
                )
                levels = [levels[j % len(levels)] for j in range(self.venv.num_envs)]
            # Levels apply to the terrains of new episodes, so every env starts one now.
            self.env.set_levels(np.asarray(levels, dtype=np.int64))
            self.venv.reset()

    def _levels(self) -> list[int] | None:
        """Every env's curriculum level (data-parallel: every rank's, rank after rank; a
        collective, so every rank calls it)."""
        if not hasattr(self.env, "levels"):
            return None
        levels = [int(x) for x in self.env.levels()]
        if self.dist is not None:
            levels = [lv for part in distributed.gather(levels, self.dist) for lv in part]
        return levels

    def payload(self, levels: list[int] | None = None) -> dict[str, Any]:
        """Everything a checkpoint holds besides `format` and `iteration` (`levels`: from
        `_levels()`, when already gathered)."""
        out = self.alg.save()
        out.update(
            {
                "iter": self.iteration,  # rsl_rl's key, so its OnPolicyRunner.load reads ours too
                "env_steps": self.env_steps,
                "wall_s": self.wall_s,
                "ppo": table_dict(self.ppo),
                "runner": table_dict(self.runner),
                "config_toml": self.config_text,
                "env": self.facts,
                "rng": {"torch": torch.get_rng_state()},
            }
        )
        if torch.cuda.is_available() and self.device.type == "cuda":
            out["rng"]["cuda"] = torch.cuda.get_rng_state_all()
        levels = self._levels() if levels is None else levels
        if levels is not None:
            out["curriculum_levels"] = levels
        if self.dist is not None:
            out["world_size"] = self.dist.world
        return out

    @property
    def writes(self) -> bool:
        """Whether this process writes the run folder (always, but for data-parallel ranks > 0)."""
        return self.dist is None or self.dist.main

    def save(self, deliver_sigint: bool = True) -> Path | None:
        """Write the checkpoint of the current iteration (and latest.pt). Data-parallel: every rank
        calls it (the curriculum levels are gathered), rank 0 writes; None on the others."""
        levels = self._levels()
        if not self.writes:
            return None
        if self.run is None:
            raise RunError("Trainer.save before attach()")
        return save_checkpoint(self.run.checkpoints, self.iteration, self.payload(levels), deliver_sigint)

    def train(self, max_iterations: int) -> int:
        """Train until the run has `max_iterations` iterations; returns the exit code (0, or 130
        after Ctrl-C, with the checkpoint of the last completed iteration written)."""
        if self.writes and self.run is None:
            raise RunError("Trainer.train before attach()")
        name = self.run.name if self.run is not None else f"rank {self.dist.rank if self.dist else 0}"
        if self.iteration >= max_iterations:
            print(f"{name}: already at iteration {self.iteration} >= max_iterations {max_iterations}; nothing to do")
            return 0
        from torch.utils.tensorboard import SummaryWriter
        from tqdm import tqdm

        csv_log = writer = None
        if self.writes:
            columns = csv_columns(self.facts["reward_terms"], int(self.env.num_levels))
            csv_log = CsvLog(self.run.metrics, columns, keep_through=self.iteration if self._resumed else None)
            writer = SummaryWriter(str(self.run.root), purge_step=self.iteration + 1 if self._resumed else None)
        bar = tqdm(
            total=max_iterations,
            initial=self.iteration,
            desc=name,
            unit="it",
            disable=not (self.runner.progress_bar and self.writes),
        )
        stats = RolloutStats(self.venv.num_envs, self.device)
        interrupted = False
        try:
            with GracefulInterrupt(also_sigterm=self.dist is not None) as stop:
                obs = self.venv.get_observations()
                self.alg.train_mode()
                while self.iteration < max_iterations:
                    obs, row = self.run_iteration(obs, stats, stop)
                    if self.dist is not None:
                        row = merge_rows(distributed.gather(row, self.dist))
                    if csv_log is not None and writer is not None:
                        csv_log.append(row)
                        for key, value in row.items():
                            if key != "iteration" and not (isinstance(value, float) and math.isnan(value)):
                                writer.add_scalar(key if "/" in key else f"perf/{key}", value, self.iteration)
                    bar.update(1)
                    bar.set_postfix_str(_postfix(row))
                    if self.iteration % self.runner.save_interval == 0 or self.iteration == max_iterations:
                        self.save()
                    if self.on_iteration is not None:
                        self.on_iteration(self)
                    if self.dist is not None:
                        # Every rank leaves at the same iteration, or the collectives would hang.
                        if distributed.any_rank(stop.requested, self.dist):
                            raise KeyboardInterrupt
                    else:
                        stop.check()
        except KeyboardInterrupt:
            interrupted = True
        finally:
            bar.close()
            if writer is not None:
                writer.close()
            if csv_log is not None:
                csv_log.close()
        if self.dist is not None:
            self._check_ranks_agree()
        if interrupted:
            # Saved under the number of the last completed update; the interrupted rollout is dropped.
            # (Only a second Ctrl-C can land inside an update, whose partly updated weights are then saved.)
            path = self.save(deliver_sigint=False)
            if self.writes:
                print(f"interrupted: saved {path} (iteration {self.iteration}); continue with --resume {self.run.root}")
            return EXIT_INTERRUPTED
        if self.writes:
            print(f"{self.run.name}: done, {self.iteration} iterations, {self.env_steps} env steps; latest: {self.run.latest}")
        return 0

    def _check_ranks_agree(self) -> None:
        """Data-parallel: every rank must hold the same weights (the gradients are all-reduced)."""
        digests = distributed.gather(distributed.weights_digest([self.alg.actor, self.alg.critic]), self.dist)
        if any(d != digests[0] for d in digests[1:]):
            raise RunError(f"data-parallel ranks hold different weights after iteration {self.iteration}")
        if self.writes:
            print(f"{self.dist.world} ranks in sync at iteration {self.iteration}")

    def run_iteration(self, obs: Any, stats: RolloutStats, stop: GracefulInterrupt) -> tuple[Any, dict[str, Any]]:
        """One rollout and one PPO update (train mode); returns the last observation and the CSV row,
        whose `perf/collect_s` and `perf/learn_s` time the two halves."""
        cfg = self.runner
        t0 = time.perf_counter()
        stats.start()
        with torch.inference_mode():
            for _ in range(cfg.num_steps_per_env):
                actions = self.alg.act(obs)
                obs, rewards, dones, extras = self.venv.step(actions)
                if cfg.check_for_nan:
                    check_nan(obs, rewards, dones)
                self.alg.process_env_step(obs, rewards, dones, extras)
                stats.add_step(rewards, dones, extras["info"])
                if self.dist is None:  # data-parallel ranks stop only between iterations, together
                    stop.check()
            self.alg.compute_returns(obs)
        t1 = time.perf_counter()
        losses = self.alg.update()
        t2 = time.perf_counter()
        steps = cfg.num_steps_per_env * self.venv.num_envs * (self.dist.world if self.dist else 1)
        self.iteration += 1
        self.env_steps += steps
        self.wall_s += t2 - t0
        row: dict[str, Any] = {
            "iteration": self.iteration,
            "env_steps": self.env_steps,
            "wall_s": self.wall_s,
            "perf/env_steps_per_s": steps / (t2 - t0),
            "perf/collect_steps_per_s": steps / (t1 - t0),
            "perf/collect_s": t1 - t0,
            "perf/learn_s": t2 - t1,
            **stats.finish(),
            "losses/learning_rate": float(self.alg.learning_rate),
            "losses/action_std": float(self.alg.get_policy().output_std.mean().item()),
        }
        row.update({f"losses/{k}": float(v) for k, v in losses.items()})
        return obs, row


def _postfix(row: dict[str, Any]) -> str:
    ret = row["episode/return"]
    rew = f"{ret:.2f}" if not math.isnan(ret) else f"{row['episode/step_reward']:.3f}/step"
    return f"steps/s={row['perf/env_steps_per_s']:.0f} reward={rew} level={row['curriculum/mean_level']:.2f}"
