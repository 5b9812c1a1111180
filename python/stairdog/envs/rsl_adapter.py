"""Adapter from a stairdog `VecEnv` (numpy in/out) to rsl_rl's `VecEnv` contract (torch, TensorDict).

The wrapped env is any object with the binding's interface (docs/architecture.md, "Python API of the
binding"): `num_envs`, `obs_dim`, `action_dim`, `obs_layout`, `proprio_dim`, `height_map_shape`,
`max_episode_length`, `reward_terms`, `config_toml`, `reset()`, `step_into(...)`. The real
`stairdog._native.VecEnv` and the test double in tests/fake_env.py both fit.

Observation groups handed to rsl_rl:
- `proprio`: `[N, 80]`, the proprioceptive values (`obs[:, :proprio_dim]`), fed to the MLPs;
- `height_map`: `[N, 1, 21, 21]`, the height grid (`obs[:, proprio_dim:]` reshaped row-major), fed
  to the CNN encoder.
Both are views of one `[N, 521]` buffer, so nothing is copied to split them.

Buffers: the env writes with `step_into` into preallocated numpy arrays. On CPU those arrays are
wrapped by `torch.from_numpy` (no copy). On CUDA they live in pinned host memory and are copied to
preallocated device tensors with `non_blocking=True`. There are two sets of buffers used in turn,
because rsl_rl keeps the observation returned by one `step()` until after the next `step()` (it
stores the pre-step observation of a transition after stepping): a returned TensorDict stays valid
until the second `step()` after it.

Episode ends: `dones = terminated | truncated` (GAE must not run across an episode boundary) and
`extras["time_outs"] = truncated & ~terminated`, which rsl_rl's PPO uses to bootstrap the value of
a timed-out state. A fall on the last step counts as a fall.
"""

from __future__ import annotations

import tomllib
from typing import Any

import numpy as np
import torch
from rsl_rl.env import VecEnv as RslVecEnv
from tensordict import TensorDict

PROPRIO = "proprio"
"""Observation group of the 1-D proprioceptive values."""
HEIGHT_MAP = "height_map"
"""Observation group of the 2-D height map, `[N, C, H, W]`."""
HEIGHT_SEGMENT = "height_grid"
"""Name of the height-map segment in `env.obs_layout`."""


def check_layout(env: Any) -> tuple[int, tuple[int, int, int]]:
    """Check that the env's layout is `proprio segments..., height_grid` with matching sizes.

    Returns `(proprio_dim, height_map_shape)`; raises `ValueError` naming the mismatch.
    """
    layout = [(str(n), int(o), int(s)) for n, o, s in env.obs_layout]
    proprio_dim = int(env.proprio_dim)
    shape = tuple(int(d) for d in env.height_map_shape)
    if len(shape) != 3:
        raise ValueError(f"height_map_shape must be (C, H, W), got {shape}")
    expected = 0
    for name, offset, size in layout:
        if offset != expected:
            raise ValueError(f"obs_layout segment '{name}' starts at {offset}, expected {expected} (segments must be contiguous)")
        expected += size
    if expected != int(env.obs_dim):
        raise ValueError(f"obs_layout sizes add up to {expected}, but obs_dim is {env.obs_dim}")
    last_name, last_offset, last_size = layout[-1]
    if last_name != HEIGHT_SEGMENT:
        raise ValueError(f"the last obs_layout segment must be '{HEIGHT_SEGMENT}', got '{last_name}'")
    if last_offset != proprio_dim:
        raise ValueError(f"'{HEIGHT_SEGMENT}' starts at {last_offset}, but proprio_dim is {proprio_dim}")
    if last_size != shape[0] * shape[1] * shape[2]:
        raise ValueError(f"'{HEIGHT_SEGMENT}' has {last_size} values, but height_map_shape is {shape}")
    return proprio_dim, shape  # type: ignore[return-value]


class _Slot:
    """One set of step buffers: numpy arrays the env writes, and torch tensors rsl_rl reads."""

    def __init__(self, n: int, obs_dim: int, proprio_dim: int, hshape: tuple[int, ...], device: torch.device):
        pin = device.type == "cuda"
        # Host side: torch-owned (so it can be pinned), exposed to the env as numpy views.
        self.h_obs = torch.zeros((n, obs_dim), dtype=torch.float32, pin_memory=pin)
        self.h_rew = torch.zeros(n, dtype=torch.float32, pin_memory=pin)
        self.h_term = torch.zeros(n, dtype=torch.bool, pin_memory=pin)
        self.h_trunc = torch.zeros(n, dtype=torch.bool, pin_memory=pin)
        self.obs_np, self.rew_np = self.h_obs.numpy(), self.h_rew.numpy()
        self.term_np, self.trunc_np = self.h_term.numpy(), self.h_trunc.numpy()
        if pin:
            self.obs = torch.zeros((n, obs_dim), dtype=torch.float32, device=device)
            self.rew = torch.zeros(n, dtype=torch.float32, device=device)
            self.term = torch.zeros(n, dtype=torch.bool, device=device)
            self.trunc = torch.zeros(n, dtype=torch.bool, device=device)
        else:
            self.obs, self.rew, self.term, self.trunc = self.h_obs, self.h_rew, self.h_term, self.h_trunc
        self.dones = torch.zeros(n, dtype=torch.bool, device=device)
        self.time_outs = torch.zeros(n, dtype=torch.bool, device=device)
        self.not_term = torch.zeros(n, dtype=torch.bool, device=device)
        self.td = TensorDict(
            {PROPRIO: self.obs[:, :proprio_dim], HEIGHT_MAP: self.obs[:, proprio_dim:].view(n, *hshape)},
            batch_size=[n],
            device=device,
        )

    def upload(self, with_step: bool) -> None:
        """Copy the host buffers to the device (no-op on CPU, where they are the same memory)."""
        if self.obs is not self.h_obs:
            self.obs.copy_(self.h_obs, non_blocking=True)
            if with_step:
                self.rew.copy_(self.h_rew, non_blocking=True)
                self.term.copy_(self.h_term, non_blocking=True)
                self.trunc.copy_(self.h_trunc, non_blocking=True)


class RslEnvAdapter(RslVecEnv):
    """rsl_rl `VecEnv` over a stairdog env; see the module docstring for layout and buffering."""

    def __init__(self, env: Any, device: str | torch.device = "cpu") -> None:
        """Wrap `env` (already constructed) and reset it once."""
        self.env = env
        self.device = torch.device(device)
        self.num_envs = int(env.num_envs)
        self.num_actions = int(env.action_dim)
        self.obs_dim = int(env.obs_dim)
        self.max_episode_length = int(env.max_episode_length)
        self.proprio_dim, self.height_map_shape = check_layout(env)
        self.cfg: dict = tomllib.loads(env.config_toml)
        self.episode_length_buf = torch.zeros(self.num_envs, dtype=torch.long, device=self.device)
        self._slots = [
            _Slot(self.num_envs, self.obs_dim, self.proprio_dim, self.height_map_shape, self.device) for _ in range(2)
        ]
        self._cur = 0
        pin = self.device.type == "cuda"
        self._h_actions = torch.zeros((self.num_envs, self.num_actions), dtype=torch.float32, pin_memory=pin)
        self._actions_np = self._h_actions.numpy()
        self.reset()

    def reset(self) -> TensorDict:
        """Reset every env (`env.reset()`); returns the new observation groups."""
        obs = np.asarray(self.env.reset(), dtype=np.float32)
        if obs.shape != (self.num_envs, self.obs_dim):
            raise ValueError(f"env.reset() returned shape {obs.shape}, expected {(self.num_envs, self.obs_dim)}")
        self._cur ^= 1  # a fresh slot, so observations handed out before stay intact
        s = self._slots[self._cur]
        s.obs_np[...] = obs
        s.upload(with_step=False)
        self.episode_length_buf.zero_()
        return s.td

    def get_observations(self) -> TensorDict:
        """The current observation groups (after the last reset or step)."""
        return self._slots[self._cur].td

    def step(self, actions: torch.Tensor) -> tuple[TensorDict, torch.Tensor, torch.Tensor, dict]:
        """Step every env with `actions` `[N, num_actions]`; returns `(obs, rewards, dones, extras)`.

        `extras` holds `time_outs` (bool `[N]`), `log` (scalars with "/" names, rsl_rl style) and
        `info` (the env's info dict as returned, for stairdog's own metrics).
        """
        # A blocking copy: it also waits for the previous step's non-blocking uploads.
        self._h_actions.copy_(actions.detach())
        self._cur ^= 1
        s = self._slots[self._cur]
        info = self.env.step_into(self._actions_np, s.obs_np, s.rew_np, s.term_np, s.trunc_np)
        s.upload(with_step=True)
        torch.logical_or(s.term, s.trunc, out=s.dones)
        torch.logical_not(s.term, out=s.not_term)
        torch.logical_and(s.trunc, s.not_term, out=s.time_outs)
        self.episode_length_buf += 1
        self.episode_length_buf.masked_fill_(s.dones, 0)
        extras = {"time_outs": s.time_outs, "log": step_log(info), "info": info}
        return s.td, s.rew, s.dones, extras


def step_log(info: dict) -> dict[str, float]:
    """The scalar metrics of one step's info dict, named with their "/" namespace.

    Episode means appear only for steps where episodes ended (`count > 0`).
    """
    log: dict[str, float] = {}
    episode = info.get("episode", {})
    if episode.get("count", 0) > 0:
        log.update({k: float(v) for k, v in episode.items() if k != "count"})
    if "curriculum/mean_level" in info:
        log["curriculum/mean_level"] = float(info["curriculum/mean_level"])
    return log
