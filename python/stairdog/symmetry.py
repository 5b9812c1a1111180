"""Left-right mirror of observations and actions, for rsl_rl's symmetry data augmentation (ours).

The Go2 and the stairs' physics are symmetric under the reflection y -> -y of the body frame, so
every rollout sample has a mirrored twin that is just as valid: the robot on the mirrored stairs
(a left turn for a right one) doing the mirrored thing. With `ppo.symmetry_augmentation` rsl_rl's
`Symmetry` extension appends the twins to every PPO mini-batch (Mittal et al., ICRA 2024), so the
policy learns both turn senses from either. Why: the turning-stair policies were found one-sided
(docs/training.md, Log, twenty-second session): with the test levels' turn senses flipped, the
shipped L-shaped policy is better on right turns and the one trained from the straight policy on
left turns, by up to 33 points at equal risers, though both were trained on both senses.

The maps are built from the observation layout and joint names the native module reports, not
hard-coded: in the body frame a reflection negates y of a vector (linear velocity, gravity, the
goal's position) and the x and z components of an axial one (angular velocity); the goal's yaw
changes sign; joints swap with the other side's (FL <-> FR, RL <-> RR) and the hip (abduction)
joints change sign (the default pose is symmetric: hips at +-0.1 rad); the foot-height rings swap
feet and mirror their angles (point i at i * 360/n degrees goes to point (n - i) mod n); the
height grid's columns (body y) are reversed.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch
from rsl_rl.extensions import Symmetry
from tensordict import TensorDict

from stairdog.envs.rsl_adapter import HEIGHT_MAP, PROPRIO

MIRROR_SIDE = {"FL": "FR", "FR": "FL", "RL": "RR", "RR": "RL"}


def joint_map(joint_names: list[str]) -> tuple[np.ndarray, np.ndarray]:
    """(index, sign): mirrored[j] = sign[j] * x[index[j]] for per-joint vectors."""
    pos = {n: i for i, n in enumerate(joint_names)}
    index, sign = [], []
    for name in joint_names:
        leg, rest = name.split("_", 1)
        if leg not in MIRROR_SIDE:
            raise ValueError(f"joint {name!r}: no leg prefix among {sorted(MIRROR_SIDE)}")
        other = f"{MIRROR_SIDE[leg]}_{rest}"
        if other not in pos:
            raise ValueError(f"joint {name!r} has no mirror joint {other!r}")
        index.append(pos[other])
        sign.append(-1.0 if rest.startswith("hip") else 1.0)
    return np.array(index), np.array(sign, dtype=np.float32)


def leg_map(joint_names: list[str]) -> np.ndarray:
    """For each leg, in the order the joint names list them (the order of the feet in the
    observation), the index of its mirror leg."""
    legs = list(dict.fromkeys(name.split("_", 1)[0] for name in joint_names))
    missing = [leg for leg in legs if MIRROR_SIDE.get(leg) not in legs]
    if missing:
        raise ValueError(f"legs {missing} have no mirror leg among {legs}")
    return np.array([legs.index(MIRROR_SIDE[leg]) for leg in legs])


def proprio_map(layout: list[tuple[str, int, int]], joint_names: list[str]) -> tuple[np.ndarray, np.ndarray]:
    """(index, sign) over the flat proprioceptive part of the observation (every segment of
    `layout` but the height grid)."""
    segs = {name: (off, size) for name, off, size in layout if name != "height_grid"}
    dim = max(off + size for off, size in segs.values())
    index, sign = np.arange(dim), np.ones(dim, dtype=np.float32)
    j_index, j_sign = joint_map(joint_names)
    per_segment = {
        "base_lin_vel": (np.arange(3), np.array([1.0, -1.0, 1.0])),
        "base_ang_vel": (np.arange(3), np.array([-1.0, 1.0, -1.0])),
        "projected_gravity": (np.arange(3), np.array([1.0, -1.0, 1.0])),
        "joint_pos": (j_index, j_sign),
        "joint_vel": (j_index, j_sign),
        "last_action": (j_index, j_sign),
        "goal": (np.arange(3), np.array([1.0, -1.0, -1.0])),  # x, y in the body frame, yaw error
    }
    for name, (off, size) in segs.items():
        if name == "foot_heights":
            foot = leg_map(joint_names)
            feet = len(foot)
            n = size // feet
            if n * feet != size:
                raise ValueError(f"foot_heights has {size} values, not a multiple of {feet} feet")
            idx = np.array([foot[f] * n + (n - i) % n for f in range(feet) for i in range(n)])
            index[off : off + size], sign[off : off + size] = off + idx, 1.0
        elif name in per_segment:
            idx, sg = per_segment[name]
            if len(idx) != size:
                raise ValueError(f"observation segment {name!r} has {size} values, the mirror expects {len(idx)}")
            index[off : off + size], sign[off : off + size] = off + idx, sg
        else:
            raise ValueError(f"no mirror rule for observation segment {name!r}")
    return index, sign


class Mirror:
    """The reflection on torch tensors: proprio `[B, P]`, height map `[B, C, H, W]` (W is body y),
    actions `[B, 12]`."""

    def __init__(self, layout: list[tuple[str, int, int]], joint_names: list[str]) -> None:
        p_index, p_sign = proprio_map(layout, joint_names)
        a_index, a_sign = joint_map(joint_names)
        self.p_index, self.p_sign = torch.as_tensor(p_index), torch.as_tensor(p_sign)
        self.a_index, self.a_sign = torch.as_tensor(a_index), torch.as_tensor(a_sign)

    def proprio(self, x: torch.Tensor) -> torch.Tensor:
        return x[..., self.p_index.to(x.device)] * self.p_sign.to(x.device, x.dtype)

    def height_map(self, h: torch.Tensor) -> torch.Tensor:
        return torch.flip(h, dims=[-1])

    def actions(self, a: torch.Tensor) -> torch.Tensor:
        return a[..., self.a_index.to(a.device)] * self.a_sign.to(a.device, a.dtype)


def make_augmentation(env: Any) -> Any:
    """rsl_rl's `data_augmentation_func` for `env` (anything with `obs_layout` and `joint_names`):
    returns `(obs, actions)` with the originals first and their mirrored twins after them."""
    mirror = Mirror(list(env.obs_layout), list(env.joint_names))

    def augment(env: Any = None, obs: Any = None, actions: torch.Tensor | None = None) -> tuple[Any, Any]:
        out_obs = None
        if obs is not None:
            other = set(obs.keys()) - {PROPRIO, HEIGHT_MAP}
            if other:
                raise ValueError(f"no mirror for observation groups {sorted(other)}")
            twin = TensorDict(
                {PROPRIO: mirror.proprio(obs[PROPRIO]), HEIGHT_MAP: mirror.height_map(obs[HEIGHT_MAP])},
                batch_size=obs.batch_size,
                device=obs.device,
            )
            out_obs = torch.cat([obs, twin], dim=0)
        out_actions = None if actions is None else torch.cat([actions, mirror.actions(actions)], dim=0)
        return out_obs, out_actions

    return augment


class TwinOnlyMirrorLoss(Symmetry):
    """rsl_rl's mirror loss with one extra actor pass on the twins instead of one on originals and
    twins together (ours: same loss, same gradient, about half the term's cost).

    Without data augmentation rsl_rl's `Symmetry.compute_loss` runs the actor on the mini-batch and
    its mirrored twins (2B samples, forward and backward through the encoder), then uses the
    originals' mean actions only as a detached target. Those means are the ones PPO's own forward
    pass of the same mini-batch has just computed with the same weights (the Gaussian's mean), so
    this takes them from the actor's distribution and runs the actor on the B twins alone. With
    data augmentation on it is rsl_rl's `compute_loss` as is (the twins are then already in the
    batch). `docs/perf.md` has the update 10.5-11.5 s with rsl_rl's version, 6.1-6.6 s with this one.
    """

    def compute_loss(self, actor: Any, batch: Any, original_batch_size: int) -> torch.Tensor:
        if self.use_data_augmentation:
            return super().compute_loss(actor, batch, original_batch_size)
        n = original_batch_size
        means = actor.output_distribution_params[0]
        if means.shape[0] != n:
            raise RuntimeError(f"the actor's last distribution covers {means.shape[0]} samples, not the mini-batch's {n}")
        both, _ = self.data_augmentation_func(env=self.env, obs=batch.observations, actions=None)
        _, target = self.data_augmentation_func(env=self.env, obs=None, actions=means.detach())
        twin_means = actor(both[n:])
        loss = torch.nn.functional.mse_loss(twin_means, target[n:])
        return loss if self.use_mirror_loss else loss.detach()
