"""Type stub of `stairdog._native`, the compiled pyo3 module (crates/pyapi/src/lib.rs, sim_bench.rs).

Written by hand: change it together with the binding. tests/test_stub.py checks that it declares
exactly the names of the built module and the same constructor and method parameters.

Array arguments must be numpy arrays of the stated dtype and shape, C-contiguous (output arrays
also writeable); anything else raises a ValueError naming what was expected. Every method that
simulates releases the GIL.
"""

import os
import pathlib
from typing import Any, final

import numpy as np
from numpy.typing import NDArray

__version__: str
"""Version of the Rust crates the extension was built from."""

OBS_LAYOUT: list[tuple[str, int, int]]
"""(segment name, offset, size) of the observation, the one declaration the Rust builder, the
policy card check and `VecEnv.obs_layout` read (`obs::layout::SEGMENTS`)."""

NUM_JOINTS: int
"""Joints of the robot, the length of an action (12)."""

__all__ = [
    "VecEnv", "OnnxPolicy", "SimBatch", "Sim2SimCell", "write_sim2sim", "evaluate", "config_chain",
    "parse_override", "parse_levels", "default_policies", "__version__", "OBS_LAYOUT", "NUM_JOINTS",
]

def config_chain(path: str | os.PathLike[str]) -> tuple[list[tuple[str, str]], str]:
    """A config file's `base` chain as the Rust loader reads it, in one pass: (the files,
    base-most first, each as (path, its own tables as TOML text, `base` removed); the whole
    document deep-merged, the file over its base, `base` removed, learner tables included, as
    TOML text). ValueError naming the file for an unreadable file, invalid TOML or a `base` cycle.
    """

def parse_override(item: str) -> str:
    """One `KEY=VALUE` override (`--set`) as the TOML text of the nested table it stands for:
    the value read as TOML, else as a bare string. ValueError for a bad one."""

def parse_levels(levels: str) -> list[int]:
    """`"1-6"`, `"2-4,6"` -> sorted distinct levels, as `eval --levels` reads them; ValueError
    naming the bad part."""

def default_policies(policies: str | os.PathLike[str], terrains: list[str]) -> list[tuple[str, str, str | None]]:
    """`eval`'s default policy for each stair type from the folder `policies`: (type, file,
    note when the stage-1 policy stands in for a missing stage-2 one). ValueError when a type
    has neither."""

def evaluate(
    policy: str | os.PathLike[str],
    terrains: list[str],
    levels: list[int],
    episodes: int = 300,
    seed: int = 0,
    threads: int = 0,
    episode_s: float = 20.0,
    config: str | os.PathLike[str] | None = None,
    fallback_config: str = "configs/eval.toml",
    sets: list[str] | None = None,
    out: str | os.PathLike[str] | None = None,
    record: int = 0,
) -> tuple[str, str]:
    """The evaluation protocol of `eval --policy` on one ONNX policy: `terrains` x `levels`
    (1-based test levels), `episodes` each, for `seed`. The env config is the policy card's (else
    `fallback_config`), or `config`, with `sets` ("KEY=VALUE") applied; `episode_s` 0 lets that
    config decide the time-out. With `out`, writes metrics.csv, metrics.json and episodes.csv
    there (and `record` MCAP episodes per cell). Returns (the Markdown table, the cells as a JSON
    list). ValueError for a bad policy, terrain, level or setting. Releases the GIL.
    """

@final
class VecEnv:
    """N stair-climbing environments stepped in parallel in Rust (`stairdog_rl::VecEnv`).

    Envs whose episode ends in a step are reset automatically: their row of the returned
    observations is then the first observation of the new episode.
    """

    def __new__(
        cls, config: str | os.PathLike[str], num_envs: int, seed: int = 0, threads: int = 0
    ) -> VecEnv:
        """`num_envs` envs of the TOML config at `config` (a file in configs/), on `threads`
        threads (0: all cores). The same (config, num_envs, seed) gives the same episodes for any
        thread count. ValueError for an unreadable or invalid config.
        """

    @property
    def num_envs(self) -> int:
        """N, the number of envs."""
    @property
    def obs_dim(self) -> int:
        """Length of one observation: `proprio_dim` + the height grid (521)."""
    @property
    def action_dim(self) -> int:
        """Length of one action: one target per joint (12)."""
    @property
    def num_threads(self) -> int:
        """Threads that step the envs (resolved: never 0)."""
    @property
    def proprio_dim(self) -> int:
        """Proprioceptive values at the start of each observation (80): every segment but the grid."""
    @property
    def height_map_shape(self) -> tuple[int, int, int]:
        """(1, 21, 21): `obs[:, proprio_dim:]` reshaped, row-major, rows x forward, columns y left."""
    @property
    def obs_layout(self) -> list[tuple[str, int, int]]:
        """(segment name, offset, size) of each observation segment, in order: base_lin_vel 3,
        base_ang_vel 3, projected_gravity 3, joint_pos 12, joint_vel 12, last_action 12, goal 3,
        foot_heights 32, height_grid 441.
        """
    @property
    def step_dt(self) -> float:
        """Control step, s (0.02 in the shipped configs)."""
    @property
    def max_episode_length(self) -> int:
        """Episode time-out, control steps: the config's episode_length_s / step_dt (500 in
        stage 1).
        """
    @property
    def action_scale(self) -> float:
        """Joint target = default_joint_pos + action_scale * action: rad per unit of action
        (0.25 in the shipped configs).
        """
    @property
    def default_joint_pos(self) -> NDArray[np.float32]:
        """Standing pose the actions offset: float32 [12], rad, in `joint_names` order (a copy)."""
    @property
    def joint_names(self) -> list[str]:
        """The 12 joint names, in action and observation order."""
    @property
    def reward_terms(self) -> list[str]:
        """Active (non-zero weight) reward terms, in table order: the `<term>` of the info dict's
        `episode["reward/<term>"]` keys.
        """
    @property
    def num_levels(self) -> int:
        """Number of curriculum levels: the length of the info dict's per-level arrays."""
    @property
    def config_toml(self) -> str:
        """The fully resolved config (overrides applied, every value), as TOML."""
    def levels(self) -> NDArray[np.int64]:
        """Current curriculum level of every env: int64 [num_envs], in 0..num_levels."""
    def set_levels(self, levels: NDArray[np.int64]) -> None:
        """Set every env's curriculum level from int64 [num_envs], each in 0..num_levels;
        applies from each env's next episode. ValueError for a level out of range.
        """
    def reset(self) -> NDArray[np.float32]:
        """Reset every env; returns observations float32 [num_envs, obs_dim]."""
    def final_observations(self) -> tuple[NDArray[np.int64], NDArray[np.float32]]:
        """(indices int64 [K], observations float32 [K, obs_dim]) of the K envs whose episode
        ended in the last step: each one's last observation before its automatic reset
        (noise-free; zeros after a non-finite reset). Gymnasium's `final_obs`.
        """
    def step(
        self, actions: NDArray[np.float32]
    ) -> tuple[
        NDArray[np.float32], NDArray[np.float32], NDArray[np.bool_], NDArray[np.bool_], dict[str, Any]
    ]:
        """Step every env with actions float32 [num_envs, action_dim] (finite, else ValueError).

        Returns (obs float32 [N, obs_dim], rewards float32 [N], terminated bool [N] (fell),
        truncated bool [N] (timed out), info), where info is:

        - "episode": dict, means over the episodes that ended in this step (non-finite resets
          excluded): "count": int, how many ended; only when count > 0 also
          "reward/<term>": float (episode sum of the weighted term, one key per `reward_terms`),
          "episode/length_s": float (s), and the fractions "episode/success",
          "episode/fall", "episode/timeout": float in [0, 1].
        - "curriculum/mean_level": float, mean level over all envs after this step's promotions.
        - "curriculum/level_hist": int64 [num_levels], envs per level.
        - "curriculum/ended_by_level": int64 [num_levels], episodes that ended in this step, by
          the level they were played on (non-finite resets excluded).
        - "curriculum/success_by_level": int64 [num_levels], those of them that reached the goal.
        - "curriculum/fall_by_level": int64 [num_levels], those of them that fell.
        - "non_finite_resets": int, envs reset for a non-finite state since creation.
        """
    def step_into(
        self,
        actions: NDArray[np.float32],
        obs: NDArray[np.float32],
        rewards: NDArray[np.float32],
        terminated: NDArray[np.bool_],
        truncated: NDArray[np.bool_],
    ) -> dict[str, Any]:
        """`step` writing into preallocated arrays: obs float32 [N, obs_dim], rewards float32
        [N], terminated and truncated bool [N]; returns the info dict described in `step`.
        """

@final
class OnnxPolicy:
    """An exported ONNX policy run by tract, as the `eval` binary runs it."""

    def __new__(cls, path: str | os.PathLike[str]) -> OnnxPolicy:
        """Load `path` (ONNX from `python -m stairdog.export` with its sidecar JSON or embedded
        card); ValueError if unusable.
        """

    @property
    def obs_dim(self) -> int:
        """Length of one observation the policy reads (521)."""
    @property
    def action_dim(self) -> int:
        """Length of one action it writes (12)."""
    @property
    def path(self) -> pathlib.Path:
        """The ONNX file it was loaded from, as given."""
    def act(self, obs: NDArray[np.float32]) -> NDArray[np.float32]:
        """Actions float32 [n, action_dim] for observations float32 [n, obs_dim];
        RuntimeError if inference fails.
        """

@final
class SimBatch:
    """N Go2 worlds of the physics benchmark (`bench sim`), stepped in parallel in Rust with the
    default `SimCfg` (the training settings); they start as `bench sim` starts them, at rest.
    """

    def __new__(
        cls, worlds: int, threads: int = 1, terrain: str = "stairs", gait: str | None = None
    ) -> SimBatch:
        """`worlds` (>= 1) worlds on `terrain` ("stairs" or "flat") stepped by `threads` (>= 1)
        threads; `gait` ("stand", "trot" or "march") defaults to march on the stairs and trot on
        flat ground. ValueError for anything else.
        """

    @property
    def num_worlds(self) -> int:
        """N, the number of worlds."""
    @property
    def num_threads(self) -> int:
        """Threads that step the worlds."""
    @property
    def terrain(self) -> str:
        """Terrain name: "stairs" or "flat"."""
    @property
    def gait(self) -> str:
        """The open-loop gait of `targets`: "stand", "trot" or "march"."""
    @property
    def dt_s(self) -> float:
        """Physics time step, s."""
    @property
    def decimation(self) -> int:
        """Physics steps per control step."""
    @property
    def kp(self) -> float:
        """PD stiffness, N m/rad."""
    @property
    def kd(self) -> float:
        """PD damping, N m s/rad."""
    @property
    def torque_saturation_nm(self) -> float:
        """DC-motor torque at zero speed, N m."""
    @property
    def velocity_limit_rad_s(self) -> float:
        """DC-motor no-load speed, rad/s."""
    @property
    def friction(self) -> float:
        """Coulomb friction coefficient of every collider."""
    @property
    def gravity_m_s2(self) -> float:
        """Gravity along -z, m/s^2."""
    @property
    def effort_limits(self) -> NDArray[np.float32]:
        """URDF effort limits: float32 [12], N m, in `joint_names` order."""
    @property
    def joint_names(self) -> list[str]:
        """The 12 joint names, in target and joint_pos order."""
    @property
    def urdf_text(self) -> str:
        """The robot's URDF (the text the simulator loaded)."""
    def terrain_boxes(self) -> list[tuple[list[float], list[float], list[float]]]:
        """The terrain's boxes as (half_extents [3], position [3], quat_xyzw [4]), metres."""
    def targets(self, k: int) -> NDArray[np.float32]:
        """Joint targets of the gait at control step `k`: float32 [num_worlds, 12], rad."""
    def step(self, targets: NDArray[np.float32]) -> int:
        """One control step (`decimation` physics steps) with joint targets float32
        [num_worlds, 12], rad; returns how many worlds are stopped on a non-finite state.
        """
    def base_pos(self) -> NDArray[np.float32]:
        """Base origins: float32 [num_worlds, 3], world frame, metres."""
    def base_quat(self) -> NDArray[np.float32]:
        """Base orientations: float32 [num_worlds, 4], quaternions [x, y, z, w]."""
    def joint_pos(self) -> NDArray[np.float32]:
        """Joint angles: float32 [num_worlds, 12], rad, in `joint_names` order."""
    def is_down(self, base_pos: NDArray[np.float32]) -> NDArray[np.bool_]:
        """Whether each base origin of float32 [n, 3] `base_pos` (metres, world frame) is less
        than 0.15 m above the terrain under it (a fall test any engine can answer): bool [n].
        """
    def fallen(self) -> NDArray[np.bool_]:
        """Whether each world has fallen as `bench sim` counts it (trunk or head touched the
        terrain in the last control step, or the base is down): bool [num_worlds].
        """

def write_sim2sim(cells: list[Sim2SimCell], out: str | os.PathLike[str], meta: str) -> str:
    """Write finished cells into `out` as `eval` writes its protocol: metrics.csv, episodes.csv
    and metrics.json (`meta`, a JSON object describing the simulator, plus "cells"), each
    atomically; returns the Markdown table. ValueError for an unfinished cell or bad meta.
    """

@final
class Sim2SimCell:
    """One (stair type, test level) of `eval`'s protocol for one ONNX policy whose physics the
    caller runs in another simulator (`stairdog.sim2sim`): the same envs, terrains, starts,
    goals, observation, end rules and metrics as `eval` for the seed. Each env runs a fixed share
    of the episodes; after an episode ends, `state(i)` is the next one's spawn.

    State dicts (`state`, `step`, `observe_state`) hold float32 arrays in the world frame:
    base_pos 3, base_quat 4 (x, y, z, w), lin_vel_w 3 (of the base frame origin), ang_vel_w 3,
    q 12, qd 12, foot_pos 12 (4 foot sphere centres, xyz); for `step` and `observe_state` also
    tau 12, qdd 12, bool [4] feet, calves, thighs, hips, bools base, head, wall (contacts over the
    control step), floats power_w, abs_power_w, tau_sq (means over the control step).
    """

    def __new__(
        cls,
        policy: str | os.PathLike[str],
        terrain: str,
        level: int,
        episodes: int = 300,
        seed: int = 0,
        episode_s: float = 20.0,
        config: str | os.PathLike[str] | None = None,
        fallback_config: str = "configs/eval.toml",
        sets: list[str] | None = None,
    ) -> Sim2SimCell:
        """The cell `terrain` x `level` (1-based) for the policy, `episodes` episodes for `seed`;
        the env config is `eval`'s choice (the card's, else `fallback_config`; or `config`) with
        `sets` ("KEY=VALUE") applied. ValueError for a bad policy, terrain, level or setting.
        """
    @property
    def num_envs(self) -> int:
        """Envs of the cell."""
    @property
    def obs_dim(self) -> int:
        """Length of one observation (521)."""
    @property
    def obs_layout(self) -> list[tuple[str, int, int]]:
        """(segment name, offset, size) of each observation segment, as `VecEnv.obs_layout`."""
    @property
    def riser_m(self) -> float:
        """Riser height of the level, m."""
    @property
    def step_dt(self) -> float:
        """Control step, s."""
    @property
    def friction(self) -> float:
        """Friction coefficient of the policy's physics."""
    @property
    def gravity_m_s2(self) -> float:
        """Gravity, m/s^2."""
    @property
    def urdf_text(self) -> str:
        """The robot's URDF text (what the Rapier model was built from)."""
    @property
    def joint_names(self) -> list[str]:
        """The 12 joint names, in action and observation order."""
    @property
    def body_names(self) -> list[str]:
        """The simulated bodies (URDF links owning a body frame), base first: the row order of
        a step state's "bodies"."""
    @property
    def link_groups(self) -> list[tuple[str, str, int]]:
        """(URDF link, contact group, leg or -1) of every link with a collision shape; groups
        base, head, hip, thigh, calf, foot."""
    def record(self, path: str | os.PathLike[str], episodes: int) -> None:
        """Record the cell's first `episodes` episodes to the MCAP file `path` with `eval
        --record`'s topics; before the first step. ValueError if already recording or stepped."""
    def records(self, i: int) -> bool:
        """Whether env `i`'s current episode is recorded (its step states need "bodies")."""
    @property
    def recording(self) -> pathlib.Path | None:
        """The finished cell's recording, if it recorded."""
    def remaining(self, i: int) -> int:
        """Episodes env `i` still has to run (0: done). IndexError for a bad env."""
    def episode_index(self, i: int) -> int:
        """Episode number (in the cell) of env `i`'s current episode."""
    def terrain_id(self, i: int) -> int:
        """An id of env `i`'s current terrain: equal ids, the same colliders."""
    def terrain_pieces(self, i: int) -> list[dict[str, Any]]:
        """Env `i`'s terrain colliders: dicts with "shape" ("box" with "half_extents", or "hull"
        with "points"), "pos", "quat" (x, y, z, w) and "wall"."""
    def height_at(self, i: int, x: float, y: float) -> float:
        """Terrain height under (x, y) on env `i`'s terrain, m."""
    def state(self, i: int) -> dict[str, NDArray[np.float32]]:
        """Env `i`'s current state (after a reset: the episode's spawn)."""
    def goal(self, i: int) -> tuple[float, float, float]:
        """Env `i`'s goal (x, y, yaw)."""
    def observe(self, i: int) -> NDArray[np.float32]:
        """Observation float32 [obs_dim] of env `i`'s current state (noise-free)."""
    def observe_state(self, i: int, state: dict[str, Any]) -> NDArray[np.float32]:
        """The observation a state dict gives on env `i`'s terrain and goal (env `i` unchanged)."""
    def targets(self, action: NDArray[np.float32]) -> NDArray[np.float32]:
        """Joint targets float32 [12], rad, that an action float32 [12] sets."""
    def torques(
        self, targets: NDArray[np.float32], q: NDArray[np.float32], qd: NDArray[np.float32]
    ) -> NDArray[np.float32]:
        """PD torques float32 [12], N m: the policy's Kp/Kd clipped by the DC-motor torque-speed
        curve (the Rapier world's explicit law)."""
    def step(
        self, i: int, action: NDArray[np.float32], state: dict[str, Any]
    ) -> tuple[NDArray[np.float32], float, bool, bool, dict[str, Any] | None]:
        """One control step of env `i`: `state` is the robot after `action` acted for a control
        step (with "bodies", float32 [bodies, 7]: position and x-y-z-w orientation per body,
        while the episode is recorded). Returns (next observation, reward, terminated,
        truncated, episode): episode is a dict (reason, success, duration_s, pos_error_m,
        heading_error_rad, mean_power_w, fall_cause) when a counted episode ended, else None.
        KeyError or ValueError for a bad state dict, ValueError for a non-finite action, an env
        with no episode left or a recorded step without "bodies".
        """
    def is_done(self) -> bool:
        """Whether every env has run its share."""
    def finish(self) -> str:
        """End the cell: its result as JSON (a `metrics.json` cell). Error if episodes are missing."""
