"""`stairdog.symmetry`: the left-right mirror of observations and actions, and the trainer with
rsl_rl's symmetry augmentation on."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch
from tensordict import TensorDict

from conftest import REPO, write_config
from stairdog import VecEnv, train
from stairdog.envs.rsl_adapter import HEIGHT_MAP, PROPRIO
from stairdog.config import load_config
from stairdog.metrics import RolloutStats
from stairdog.runner import Trainer
from stairdog.runs import GracefulInterrupt, load_checkpoint
from stairdog.symmetry import Mirror, joint_map, make_augmentation, proprio_map


@pytest.fixture(scope="module")
def env():
    return VecEnv(str(REPO / "configs" / "stage1_pyramid_b.toml"), 2, seed=0, threads=1)


def test_mirroring_twice_gives_back_the_sample(env):
    m = Mirror(list(env.obs_layout), list(env.joint_names))
    g = torch.Generator().manual_seed(0)
    p = torch.randn(5, env.proprio_dim, generator=g)
    h = torch.randn(5, *env.height_map_shape, generator=g)
    a = torch.randn(5, 12, generator=g)
    assert torch.equal(m.proprio(m.proprio(p)), p)
    assert torch.equal(m.height_map(m.height_map(h)), h)
    assert torch.equal(m.actions(m.actions(a)), a)
    assert not torch.equal(m.proprio(p), p) and not torch.equal(m.actions(a), a)


def test_joints_swap_sides_and_the_hips_change_sign(env):
    names = list(env.joint_names)
    index, sign = joint_map(names)
    for j, name in enumerate(names):
        leg, rest = name.split("_", 1)
        other = {"FL": "FR", "FR": "FL", "RL": "RR", "RR": "RL"}[leg] + "_" + rest
        assert names[index[j]] == other
        assert sign[j] == (-1.0 if rest == "hip_joint" else 1.0)
    # The default pose is its own mirror (the joint observations are relative to it).
    q0 = np.asarray(env.default_joint_pos, dtype=np.float32)
    np.testing.assert_allclose(sign * q0[index], q0)


def test_vectors_flip_their_lateral_part_and_the_foot_rings_mirror_their_angles(env):
    layout = {name: (off, size) for name, off, size in env.obs_layout}
    index, sign = proprio_map(list(env.obs_layout), list(env.joint_names))
    x = np.arange(env.proprio_dim, dtype=np.float32) + 1.0
    y = sign * x[index]
    seg = lambda v, name: v[layout[name][0] : layout[name][0] + layout[name][1]]  # noqa: E731
    vx, vy, vz = seg(x, "base_lin_vel")
    assert list(seg(y, "base_lin_vel")) == [vx, -vy, vz]
    wx, wy, wz = seg(x, "base_ang_vel")
    assert list(seg(y, "base_ang_vel")) == [-wx, wy, -wz]  # an axial vector
    gx, gy, gz = seg(x, "projected_gravity")
    assert list(seg(y, "projected_gravity")) == [gx, -gy, gz]
    dx, dy, dyaw = seg(x, "goal")
    assert list(seg(y, "goal")) == [dx, -dy, -dyaw]
    # Ring point i of a foot sits at angle 2 pi i / n from the heading; its mirror image, at
    # -2 pi i / n, is the same point of the other side's foot (FL <-> FR, RL <-> RR).
    off, size = layout["foot_heights"]
    n = size // 4
    src = index[off : off + size] - off
    for f, other in enumerate([1, 0, 3, 2]):
        for i in range(n):
            k = src[f * n + i]
            assert k // n == other
            a, b = 2 * math.pi * i / n, 2 * math.pi * (k % n) / n
            assert math.isclose(math.cos(a), math.cos(b), abs_tol=1e-9)
            assert math.isclose(math.sin(a), -math.sin(b), abs_tol=1e-9)
    assert np.all(sign[off : off + size] == 1.0)


def test_the_height_grid_mirror_reverses_body_y(env):
    m = Mirror(list(env.obs_layout), list(env.joint_names))
    c, rows, cols = env.height_map_shape
    h = torch.zeros(1, c, rows, cols)
    h[0, 0, 3, 0] = 1.0  # row: body x; column 0: the most negative body y
    assert m.height_map(h)[0, 0, 3, cols - 1] == 1.0


def test_the_augmentation_puts_the_twins_after_the_originals(env):
    aug = make_augmentation(env)
    obs = TensorDict({PROPRIO: torch.randn(3, env.proprio_dim), HEIGHT_MAP: torch.randn(3, *env.height_map_shape)}, batch_size=[3])
    acts = torch.randn(3, 12)
    o2, a2 = aug(env=None, obs=obs, actions=acts)
    assert o2.batch_size[0] == 6 and a2.shape == (6, 12)
    assert torch.equal(o2[PROPRIO][:3], obs[PROPRIO]) and torch.equal(a2[:3], acts)
    m = Mirror(list(env.obs_layout), list(env.joint_names))
    assert torch.equal(o2[PROPRIO][3:], m.proprio(obs[PROPRIO]))
    assert torch.equal(o2[HEIGHT_MAP][3:], m.height_map(obs[HEIGHT_MAP]))
    assert torch.equal(a2[3:], m.actions(acts))
    assert aug(env=None, obs=None, actions=acts)[0] is None


def test_training_with_the_augmentation_runs_and_reports_the_mirror_loss(tmp_path):
    config = write_config(tmp_path, ppo={"symmetry_augmentation": True, "num_mini_batches": 1, "num_learning_epochs": 1},
                          runner={"num_envs": 8, "num_steps_per_env": 8})
    assert train.main(["--config", str(config), "--run-name", "s", "--threads", "1"]) == 0
    run = tmp_path / "runs" / "s"
    _, payload = load_checkpoint(run / "checkpoints" / "latest.pt")
    assert payload["iteration"] == 2 and payload["ppo"]["symmetry_augmentation"] is True
    assert "symmetry_augmentation = true" in (run / "config.toml").read_text()

    # One iteration by hand: rsl_rl's update sees the doubled mini-batch and reports the mirror
    # loss (the policy's disagreement with its own mirror image; logged, not trained on).
    cfg = load_config(config)
    trainer = Trainer(VecEnv(str(config), 8, seed=0, threads=1), cfg.ppo, cfg.runner, "cpu")
    assert trainer.alg.symmetry is not None and trainer.alg.symmetry.use_data_augmentation
    trainer.alg.train_mode()
    with GracefulInterrupt() as stop:
        _, row = trainer.run_iteration(trainer.venv.get_observations(), RolloutStats(8, trainer.device), stop)
    assert math.isfinite(row["losses/symmetry"]) and row["losses/symmetry"] > 0


def test_an_observation_group_without_a_mirror_is_refused(env):
    aug = make_augmentation(env)
    obs = TensorDict({PROPRIO: torch.zeros(2, env.proprio_dim), HEIGHT_MAP: torch.zeros(2, *env.height_map_shape),
                      "privileged": torch.zeros(2, 3)}, batch_size=[2])
    with pytest.raises(ValueError, match="privileged"):
        aug(env=None, obs=obs, actions=None)


def _mirror_gap(trainer, obs, venv):
    """Mean squared difference between the actor's mean action and the mirror of its mean action
    on the mirrored observation (what rsl_rl's mirror loss measures)."""
    aug = make_augmentation(venv)
    both, _ = aug(env=None, obs=obs, actions=None)
    with torch.no_grad():
        means = trainer.alg.actor(both)
    n = obs.batch_size[0]
    _, mirrored = aug(env=None, obs=None, actions=means[n:])
    return float(((means[:n] - mirrored[n:]) ** 2).mean())


def test_the_mirror_loss_pulls_the_policy_toward_its_mirror_image(tmp_path):
    # Two trainers from the same seed and start, one PPO iteration each: with the mirror loss
    # weighted the update leaves the policy closer to its own mirror image than without it.
    gaps = {}
    for coef in (0.0, 50.0):
        d = tmp_path / f"coef{coef:g}"
        d.mkdir()
        config = write_config(d, ppo={"symmetry_mirror_loss_coef": coef, "num_mini_batches": 1, "num_learning_epochs": 4},
                              runner={"num_envs": 8, "num_steps_per_env": 8})
        cfg = load_config(config)
        venv = VecEnv(str(config), 8, seed=0, threads=1)
        trainer = Trainer(venv, cfg.ppo, cfg.runner, "cpu")
        sym = trainer.alg.symmetry
        if coef == 0.0:
            assert sym is None
        else:
            assert sym is not None and sym.use_mirror_loss and not sym.use_data_augmentation
            assert sym.mirror_loss_coeff == coef
        obs = trainer.venv.get_observations()
        before = _mirror_gap(trainer, obs, venv)
        trainer.alg.train_mode()
        with GracefulInterrupt() as stop:
            trainer.run_iteration(trainer.venv.get_observations(), RolloutStats(8, trainer.device), stop)
        trainer.alg.eval_mode()
        gaps[coef] = (before, _mirror_gap(trainer, obs, venv))
    assert gaps[0.0][0] == pytest.approx(gaps[50.0][0])  # the same start
    assert gaps[50.0][1] < gaps[0.0][1]
    assert gaps[50.0][1] < gaps[50.0][0]


def test_a_negative_mirror_loss_weight_is_refused(tmp_path):
    config = write_config(tmp_path, ppo={"symmetry_mirror_loss_coef": -1.0}, runner={"num_envs": 4, "num_steps_per_env": 4})
    cfg = load_config(config)
    with pytest.raises(ValueError, match="symmetry_mirror_loss_coef"):
        Trainer(VecEnv(str(config), 4, seed=0, threads=1), cfg.ppo, cfg.runner, "cpu")


def test_the_twin_only_mirror_loss_gives_rsl_rls_loss_and_gradient(tmp_path):
    # One mini-batch, PPO's forward pass on it, then the mirror term both ways: ours (the actor
    # on the twins alone, the originals' means from PPO's pass) and rsl_rl's `Symmetry` (the actor
    # on originals and twins). Same loss, same gradient on every parameter.
    from rsl_rl.extensions import Symmetry

    from stairdog.symmetry import TwinOnlyMirrorLoss

    config = write_config(tmp_path, ppo={"symmetry_mirror_loss_coef": 1.0, "num_mini_batches": 1, "num_learning_epochs": 1},
                          runner={"num_envs": 8, "num_steps_per_env": 8})
    cfg = load_config(config)
    venv = VecEnv(str(config), 8, seed=0, threads=1)
    trainer = Trainer(venv, cfg.ppo, cfg.runner, "cpu")
    alg = trainer.alg
    assert isinstance(alg.symmetry, TwinOnlyMirrorLoss)
    reference = Symmetry(env=alg.symmetry.env, data_augmentation_func=alg.symmetry.data_augmentation_func,
                         use_mirror_loss=True, mirror_loss_coeff=1.0)
    obs = trainer.venv.get_observations()
    # A policy that is not symmetric yet: perturb the weights so that the gap is clearly nonzero.
    torch.manual_seed(1)
    with torch.no_grad():
        for p in alg.actor.parameters():
            p.add_(0.05 * torch.randn_like(p))
    params = [p for p in alg.actor.parameters() if p.requires_grad]

    def loss_and_grads(sym):
        alg.actor.zero_grad()
        batch = type("Batch", (), {"observations": obs.clone()})()
        alg.actor(batch.observations, stochastic_output=True)
        loss = sym.compute_loss(alg.actor, batch, obs.batch_size[0])
        loss.backward()
        return float(loss.detach()), [None if p.grad is None else p.grad.clone() for p in params]

    ours, g_ours = loss_and_grads(alg.symmetry)
    theirs, g_theirs = loss_and_grads(reference)
    assert ours > 1e-6
    assert ours == pytest.approx(theirs, rel=1e-5)
    for a, b in zip(g_ours, g_theirs, strict=True):
        assert (a is None) == (b is None)
        if a is not None:
            torch.testing.assert_close(a, b, rtol=1e-4, atol=1e-7)
    assert any(a is not None and float(a.abs().max()) > 0 for a in g_ours)
