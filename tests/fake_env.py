"""A numpy test double of `stairdog._native.VecEnv` (docs/architecture.md, "Python API of the binding").

Same constructor, attributes, methods, errors and info dict as the contract; the "physics" is a
toy: the reward is highest when the action matches a target read off the `goal` segment of the
observation, episodes time out after `max_episode_length` steps, and envs "fall" at random (more
often with large actions). Used by the tests only, never by the package.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
from stairdog._native import NUM_JOINTS, OBS_LAYOUT

LAYOUT = [(name, size) for name, _offset, size in OBS_LAYOUT]
"""The observation segments, as the Rust crates declare them."""
JOINTS = [f"{leg}_{part}_joint" for leg in ("FL", "FR", "RL", "RR") for part in ("hip", "thigh", "calf")]
NUM_LEVELS = 10


class FakeVecEnv:
    """Toy vectorised env with the binding's interface."""

    reward_terms = ["goal_distance_tanh", "action_rate_l2"]
    fall_probability = 0.02
    default_max_episode_length = 20

    def __init__(self, config: str, num_envs: int, seed: int = 0, threads: int = 0, *, raise_at_step: int | None = None):
        """`raise_at_step`: raise KeyboardInterrupt from the step with this index (0-based, counted over
        the env's life) to imitate a Ctrl-C landing inside the env."""
        path = Path(config)
        if not path.is_file():
            raise FileNotFoundError(f"config file not found: {config}")
        with open(path, "rb") as f:
            data = tomllib.load(f)
        if not isinstance(num_envs, int) or num_envs < 1:
            raise ValueError(f"num_envs must be >= 1, got {num_envs}")
        self.config_path = str(config)
        self.config_keys = sorted(data)
        self.seed = seed
        self.num_envs = num_envs
        self.num_threads = threads or 1
        self.obs_layout = []
        offset = 0
        for name, size in LAYOUT:
            self.obs_layout.append((name, offset, size))
            offset += size
        self.obs_dim = offset
        self.action_dim = NUM_JOINTS
        self.proprio_dim = dict((n, o) for n, o, _ in OBS_LAYOUT)["height_grid"]
        self.height_map_shape = (1, 21, 21)
        self.step_dt = 0.02
        self.max_episode_length = self.default_max_episode_length
        self.num_levels = NUM_LEVELS
        self.action_scale = 0.25
        self.default_joint_pos = np.array([0.0, 0.8, -1.5] * 4, dtype=np.float32)
        self.joint_names = list(JOINTS)
        self.config_toml = f"# resolved by FakeVecEnv from {path.name}\n[task]\nepisode_length_s = {self.max_episode_length * self.step_dt!r}\n"
        self._raise_at = raise_at_step
        self._steps_taken = 0
        self._rng = np.random.default_rng(seed)
        self._t = np.zeros(num_envs, dtype=np.int64)
        self._last_action = np.zeros((num_envs, 12), dtype=np.float32)
        self._goal = np.zeros((num_envs, 3), dtype=np.float32)
        self._term_sums = np.zeros((num_envs, len(self.reward_terms)), dtype=np.float64)
        self._levels = np.zeros(num_envs, dtype=np.int64)
        self.non_finite_resets = 0
        self.step_calls = 0

    # -- contract -----------------------------------------------------------------------------
    def reset(self) -> np.ndarray:
        """Reset every env; the first observation `[N, 521]`."""
        self._reset_envs(np.ones(self.num_envs, dtype=bool))
        obs = np.empty((self.num_envs, self.obs_dim), dtype=np.float32)
        self._write_obs(obs)
        return obs

    def step(self, actions: np.ndarray) -> tuple:
        """Step all envs; `(obs, rew, terminated, truncated, info)` in new arrays."""
        n = self.num_envs
        obs = np.empty((n, self.obs_dim), dtype=np.float32)
        rew = np.empty(n, dtype=np.float32)
        term = np.empty(n, dtype=bool)
        trunc = np.empty(n, dtype=bool)
        info = self.step_into(actions, obs, rew, term, trunc)
        return obs, rew, term, trunc, info

    def step_into(self, actions, obs, rew, terminated, truncated) -> dict:
        """Step all envs, writing into the caller's arrays; returns the info dict."""
        n = self.num_envs
        _check_array("actions", actions, np.float32, (n, self.action_dim))
        if not np.isfinite(actions).all():
            bad = int(np.argwhere(~np.isfinite(actions))[0][0])
            raise ValueError(f"actions must be finite; env {bad} has a non-finite action")
        _check_array("obs", obs, np.float32, (n, self.obs_dim), out=True)
        _check_array("rew", rew, np.float32, (n,), out=True)
        _check_array("terminated", terminated, np.bool_, (n,), out=True)
        _check_array("truncated", truncated, np.bool_, (n,), out=True)
        if self._raise_at is not None and self._steps_taken == self._raise_at:
            self._steps_taken += 1
            raise KeyboardInterrupt
        self._steps_taken += 1
        self.step_calls += 1

        target = np.tanh(self._goal[:, :1] + np.linspace(-1, 1, 12, dtype=np.float32)[None, :] * self._goal[:, 1:2])
        terms = np.stack(
            [
                np.exp(-np.mean((actions - target) ** 2, axis=1)),  # goal_distance_tanh stand-in
                -0.01 * np.sum((actions - self._last_action) ** 2, axis=1),  # action_rate_l2
            ],
            axis=1,
        )
        rew[:] = terms.sum(axis=1)
        self._term_sums += terms
        self._last_action[:] = actions
        self._t += 1
        p_fall = self.fall_probability * (1.0 + np.mean(np.abs(actions), axis=1))
        terminated[:] = self._rng.random(n) < p_fall
        truncated[:] = (self._t >= self.max_episode_length) & ~terminated
        done = terminated | truncated
        played = self._levels.copy()
        episode = self._episode_means(done, terminated, truncated)
        self._reset_envs(done)
        self._write_obs(obs)
        return {
            "episode": episode,
            "curriculum/mean_level": float(self._levels.mean()),
            "curriculum/level_hist": np.bincount(self._levels, minlength=NUM_LEVELS).astype(np.int64),
            "curriculum/ended_by_level": np.bincount(played[done], minlength=NUM_LEVELS).astype(np.int64),
            "curriculum/success_by_level": np.zeros(NUM_LEVELS, dtype=np.int64),
            "curriculum/fall_by_level": np.bincount(played[terminated], minlength=NUM_LEVELS).astype(np.int64),
            "non_finite_resets": self.non_finite_resets,
        }

    # -- toy internals ------------------------------------------------------------------------
    def levels(self) -> np.ndarray:
        """Current curriculum level of every env (as the binding's `levels()`)."""
        return self._levels.copy()

    def set_levels(self, levels: np.ndarray) -> None:
        """Put every env on a level (what resuming needs; proposed for the binding)."""
        levels = np.asarray(levels, dtype=np.int64)
        if levels.shape != (self.num_envs,) or levels.min() < 0 or levels.max() >= NUM_LEVELS:
            raise ValueError(f"levels must be int64 [{self.num_envs}] in 0..{NUM_LEVELS - 1}")
        self._levels = levels.copy()

    def _episode_means(self, done, terminated, truncated) -> dict:
        count = int(done.sum())
        if count == 0:
            return {"count": 0}
        success = truncated & (self._rng.random(self.num_envs) < 0.5)
        self._levels = np.clip(self._levels + success.astype(np.int64) - terminated.astype(np.int64), 0, NUM_LEVELS - 1)
        out: dict = {"count": count}
        for i, term in enumerate(self.reward_terms):
            out[f"reward/{term}"] = float(self._term_sums[done, i].mean())
        out["episode/length_s"] = float(self._t[done].mean() * self.step_dt)
        out["episode/success"] = float(success[done].mean())
        out["episode/fall"] = float(terminated[done].mean())
        out["episode/timeout"] = float(truncated[done].mean())
        # Its falls are all tilts, none touching a wall.
        out.update({"episode/fall_base": 0.0, "episode/fall_head": 0.0, "episode/fall_tilt": out["episode/fall"],
                    "episode/fall_wall": 0.0, "episode/fall_off_path": 0.0})
        return out

    def _reset_envs(self, mask: np.ndarray) -> None:
        k = int(mask.sum())
        if k == 0:
            return
        self._t[mask] = 0
        self._last_action[mask] = 0.0
        self._term_sums[mask] = 0.0
        self._goal[mask] = self._rng.uniform(-1.0, 1.0, size=(k, 3)).astype(np.float32)

    def _write_obs(self, obs: np.ndarray) -> None:
        obs[:] = self._rng.standard_normal(obs.shape, dtype=np.float32) * 0.1
        off = {name: (o, s) for name, o, s in self.obs_layout}
        o, s = off["last_action"]
        obs[:, o : o + s] = self._last_action
        o, s = off["goal"]
        obs[:, o : o + s] = self._goal
        o, s = off["height_grid"]
        obs[:, o : o + s] += (self._levels[:, None] * 0.02).astype(np.float32)


class ScriptedEnv(FakeVecEnv):
    """Fake env whose terminated/truncated flags follow a script and which records what it got."""

    def __init__(self, *args, script=None, **kwargs):
        super().__init__(*args, **kwargs)
        self.script = list(script or [])
        self.seen_actions: list[np.ndarray] = []
        self.last_obs: np.ndarray | None = None

    def step_into(self, actions, obs, rew, terminated, truncated):
        self.seen_actions.append(actions.copy())
        self.seen_flags = actions.flags.c_contiguous, actions.dtype
        info = super().step_into(actions, obs, rew, terminated, truncated)
        if self.script:
            term, trunc = self.script.pop(0)
            terminated[:] = term
            truncated[:] = trunc
        self.last_obs = obs.copy()
        return info


def _check_array(name: str, a, dtype, shape, out: bool = False) -> None:
    if not isinstance(a, np.ndarray):
        raise TypeError(f"{name} must be a numpy array, got {type(a).__name__}")
    if a.dtype != dtype:
        raise ValueError(f"{name} must have dtype {np.dtype(dtype).name}, got {a.dtype}")
    if a.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got {a.shape}")
    if not a.flags.c_contiguous:
        raise ValueError(f"{name} must be C-contiguous")
    if out and not a.flags.writeable:
        raise ValueError(f"{name} must be writeable")
