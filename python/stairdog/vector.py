"""Gymnasium's vector API over the Rust env: `stairdog.make_vec("Stairdog-Straight-v0", num_envs=64)`.

    import stairdog
    envs = stairdog.make_vec("Stairdog-Straight-v0", num_envs=64, seed=0)
    obs, info = envs.reset(seed=0)
    obs, reward, terminated, truncated, info = envs.step(envs.action_space.sample())

`StairdogVectorEnv` is a `gymnasium.vector.VectorEnv` with `AutoresetMode.SAME_STEP`: an env whose
episode ends in a step is reset in that same step, its row of `obs` is the new episode's first
observation, and `info["final_obs"]` (object array, `None` where no episode ended) holds the
last observation of the one that ended, with `info["_final_obs"]` the mask, as Gymnasium
documents. `terminated` is a fall, `truncated` a time-out. `info["episode"]` and the
`curriculum/*` entries are the native env's (see `stairdog._native.VecEnv.step`).

`reset(seed=s)` rebuilds the native env with seed `s` (its episodes are a function of the seed),
so the same seed gives the same observations; `reset()` without a seed starts new episodes of
the current env.
"""

from __future__ import annotations

import os
import tomllib
from typing import Any, Mapping

import numpy as np

try:
    import gymnasium as gym
    from gymnasium.vector import AutoresetMode, VectorEnv
except ImportError as e:  # pragma: no cover - exercised only without the extra
    raise ImportError("stairdog.make_vec needs gymnasium: pip install -e '.[gym]'") from e

from stairdog.tasks import overridden


class StairdogVectorEnv(VectorEnv):
    """`num_envs` Rust stair-climbing envs as one Gymnasium vector env."""

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": []}

    def __init__(
        self,
        task: str | os.PathLike[str],
        num_envs: int,
        seed: int = 0,
        threads: int = 0,
        overrides: Mapping[str, Any] | None = None,
    ) -> None:
        """`task`: a task name (`configs/tasks.toml`) or a config file; `overrides`: config
        keys to change (`{"task.episode_length_s": 5.0}`), checked like the file."""
        self._args = (task, num_envs, threads, overrides)
        self._env = self._build(seed)
        self.num_envs = int(self._env.num_envs)
        d = int(self._env.obs_dim)
        clip = float(tomllib.loads(self._env.config_toml)["action"]["clip"])
        self.single_observation_space = gym.spaces.Box(-np.inf, np.inf, (d,), np.float32)
        self.single_action_space = gym.spaces.Box(-clip, clip, (int(self._env.action_dim),), np.float32)
        self.observation_space = gym.vector.utils.batch_space(self.single_observation_space, self.num_envs)
        self.action_space = gym.vector.utils.batch_space(self.single_action_space, self.num_envs)
        self.spec = None
        self.render_mode = None
        self.closed = False

    def _build(self, seed: int) -> Any:
        """The native env of this task, overrides and size, for `seed`."""
        from stairdog import VecEnv

        task, num_envs, threads, overrides = self._args
        with overridden(task, overrides) as path:
            return VecEnv(str(path), num_envs, seed=seed, threads=threads)

    @property
    def native(self) -> Any:
        """The underlying `stairdog.VecEnv` (levels, config, layout)."""
        return self._env

    def reset(self, *, seed: int | list[int] | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        """New episodes in every env; with `seed` (an int, or a list whose first entry is used),
        the env is rebuilt from that seed first."""
        super().reset(seed=seed)
        if isinstance(seed, (list, tuple)):
            seed = seed[0]
        if seed is not None:
            self._env = self._build(int(seed))
        return self._env.reset(), {}

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """One control step of every env (actions float32 [num_envs, 12], clipped by the env)."""
        a = np.ascontiguousarray(actions, dtype=np.float32)
        if a.shape != (self.num_envs, self.single_action_space.shape[0]):
            raise ValueError(f"actions must have shape {(self.num_envs, self.single_action_space.shape[0])}, got {a.shape}")
        obs, rew, term, trunc, info = self._env.step(a)
        done = term | trunc
        if done.any():
            idx, final = self._env.final_observations()
            final_obs = np.full(self.num_envs, None, dtype=object)
            for k, i in enumerate(idx):
                final_obs[i] = final[k]
            info["final_obs"] = final_obs
            info["_final_obs"] = done.copy()
        return obs, rew.astype(np.float32, copy=False), term, trunc, info

    def close_extras(self, **kwargs: Any) -> None:
        """Nothing to release beyond the native env, freed with this object."""


def make_vec(
    task: str | os.PathLike[str],
    num_envs: int = 1,
    seed: int = 0,
    threads: int = 0,
    overrides: Mapping[str, Any] | None = None,
) -> StairdogVectorEnv:
    """A `gymnasium.vector.VectorEnv` of `num_envs` envs of a task name or config file."""
    return StairdogVectorEnv(task, num_envs, seed=seed, threads=threads, overrides=overrides)


def _registered(name: str) -> Any:
    def create(num_envs: int = 1, **kwargs: Any) -> StairdogVectorEnv:
        return make_vec(name, num_envs=num_envs, **kwargs)

    return create


for _name in ("Stairdog-Pyramid-v0", "Stairdog-Straight-v0", "Stairdog-LShaped-v0", "Stairdog-Spiral-v0"):
    if _name not in gym.registry:
        # `gymnasium.make_vec(name, num_envs=...)` works too once stairdog is imported.
        gym.register(id=_name, vector_entry_point=_registered(_name))
