"""The paper's actor-critic from rsl_rl's CNNModel: one shared CNN encoder (128 features), two MLPs
of 128-128-64 with their own weights, an optimizer that steps each parameter once, and an encoder
that runs once where actor and critic see the same observations."""

from __future__ import annotations

import contextlib
import warnings

import pytest
import torch
from rsl_rl.algorithms import PPO
from torch import nn

from conftest import STAGE1
from fake_env import FakeVecEnv
from stairdog.config import PpoCfg
from stairdog.envs import HEIGHT_MAP, RslEnvAdapter
from stairdog.models import ReusingCNN, SharedEncoderPPO, build_actor, build_algorithm, rsl_train_cfg, unique_parameters


@pytest.fixture
def alg_env():
    env = RslEnvAdapter(FakeVecEnv(str(STAGE1), 8), device="cpu")
    torch.manual_seed(0)
    return build_algorithm(env.get_observations(), env, PpoCfg(), num_steps_per_env=4, device="cpu"), env


def rollout_and_update(alg, env: RslEnvAdapter, steps: int) -> None:
    """What the trainer does in one iteration: a rollout of `steps` steps, then one PPO update."""
    obs = env.get_observations()
    with torch.inference_mode():
        for _ in range(steps):
            actions = alg.act(obs)
            obs, rew, dones, extras = env.step(actions)
            alg.process_env_step(obs, rew, dones, extras)
        alg.compute_returns(obs)
    alg.update()


def linear_widths(mlp: nn.Module) -> list[tuple[int, int]]:
    return [(m.in_features, m.out_features) for m in mlp.modules() if isinstance(m, nn.Linear)]


def test_actor_and_critic_share_one_encoder_with_128_features(alg_env):
    alg, _ = alg_env
    assert alg.actor.cnns is alg.critic.cnns
    assert alg.actor.cnns[HEIGHT_MAP].output_dim == 128
    convs = [m for m in alg.actor.cnns[HEIGHT_MAP] if isinstance(m, nn.Conv2d)]
    pools = [m for m in alg.actor.cnns[HEIGHT_MAP] if isinstance(m, nn.MaxPool2d)]
    assert len(convs) == 3 and len(pools) == 2  # shallow conv + pooling
    x = torch.randn(5, 1, 21, 21)
    assert alg.actor.cnns[HEIGHT_MAP](x).shape == (5, 128)


def test_mlps_are_128_128_64_with_their_own_weights(alg_env):
    alg, _ = alg_env
    assert linear_widths(alg.actor.mlp) == [(208, 128), (128, 128), (128, 64), (64, 12)]
    assert linear_widths(alg.critic.mlp) == [(208, 128), (128, 128), (128, 64), (64, 1)]
    actor_mlp = {id(p) for p in alg.actor.mlp.parameters()}
    assert not actor_mlp & {id(p) for p in alg.critic.mlp.parameters()}


def test_rsl_rl_alone_would_give_adam_the_encoder_twice():
    # Why SharedEncoderPPO exists: plain rsl_rl PPO with share_cnn_encoders duplicates parameters.
    env = RslEnvAdapter(FakeVecEnv(str(STAGE1), 8), device="cpu")
    cfg = rsl_train_cfg(PpoCfg(), 4)
    cfg["algorithm"]["class_name"] = PPO
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        plain = PPO.construct_algorithm(env.get_observations(), env, cfg, "cpu")
    params = plain.optimizer.param_groups[0]["params"]
    assert len(params) > len({id(p) for p in params})


def test_optimizer_holds_every_parameter_exactly_once(alg_env):
    alg, _ = alg_env
    params = [p for g in alg.optimizer.param_groups for p in g["params"]]
    ids = [id(p) for p in params]
    assert len(ids) == len(set(ids))
    assert set(ids) == {id(p) for p in unique_parameters(alg.actor, alg.critic)}
    encoder = {id(p) for p in alg.actor.cnns.parameters()}
    assert encoder <= set(ids)


def test_one_update_trains_encoder_and_both_mlps_and_steps_adam_once(alg_env):
    alg, env = alg_env
    snap = lambda mod: [p.detach().clone() for p in mod.parameters()]  # noqa: E731
    encoder, actor_mlp, critic_mlp = snap(alg.actor.cnns), snap(alg.actor.mlp), snap(alg.critic.mlp)
    rollout_and_update(alg, env, 4)
    moved = lambda mod, old: all(not torch.equal(p, q) for p, q in zip(mod.parameters(), old))  # noqa: E731
    assert moved(alg.actor.cnns, encoder)
    assert moved(alg.actor.mlp, actor_mlp)
    assert moved(alg.critic.mlp, critic_mlp)
    steps = {int(s["step"]) for s in alg.optimizer.state.values()}
    cfg = PpoCfg()
    assert steps == {cfg.num_learning_epochs * cfg.num_mini_batches}  # once per mini-batch, encoder included


def test_a_conv_stack_of_the_wrong_width_is_an_error():
    with pytest.raises(ValueError, match="cnn_features"):
        build_actor(PpoCfg(cnn_output_channels=[16, 32, 64]), 80, (1, 21, 21), 12)
    with pytest.raises(ValueError, match="cnn_kernel_sizes"):
        build_actor(PpoCfg(cnn_kernel_sizes=[5, 3]), 80, (1, 21, 21), 12)


def one_iteration(reuse: bool) -> tuple[dict[str, torch.Tensor], int]:
    """A 4-step rollout and one update from seed 0; the weights after it and the reuse count."""
    env = RslEnvAdapter(FakeVecEnv(str(STAGE1), 8), device="cpu")
    torch.manual_seed(0)
    # float32 on any CPU: with "auto", one with native bfloat16 would autocast the encoder, which
    # needs the reusing encoder (the bfloat16 test below bounds that rounding on its own).
    alg = build_algorithm(
        env.get_observations(), env, PpoCfg(), num_steps_per_env=4, device="cpu", reuse_encoder=reuse, encoder_bf16=False
    )
    rollout_and_update(alg, env, 4)
    weights = {f"actor.{k}": v for k, v in alg.actor.state_dict().items()}
    weights.update({f"critic.{k}": v for k, v in alg.critic.state_dict().items()})
    return weights, getattr(alg.actor.cnns[HEIGHT_MAP], "reused", 0)


def test_reusing_the_encoder_output_trains_as_two_encoder_passes_would():
    reused_w, reused = one_iteration(True)
    plain_w, not_reused = one_iteration(False)
    cfg = PpoCfg()
    assert not_reused == 0
    assert reused == 4 + cfg.num_learning_epochs * cfg.num_mini_batches  # once per act, once per mini-batch
    assert reused_w.keys() == plain_w.keys()
    for k in plain_w:
        assert torch.allclose(reused_w[k], plain_w[k], rtol=1e-4, atol=1e-6), k


def test_the_encoder_starts_from_the_weights_rsl_rl_would_build_under_the_same_keys():
    env = RslEnvAdapter(FakeVecEnv(str(STAGE1), 8), device="cpu")
    torch.manual_seed(0)
    ours = build_algorithm(env.get_observations(), env, PpoCfg(), num_steps_per_env=4, device="cpu")
    torch.manual_seed(0)
    with contextlib.redirect_stdout(None):
        theirs = SharedEncoderPPO.construct_algorithm(env.get_observations(), env, rsl_train_cfg(PpoCfg(), 4), "cpu")
    assert isinstance(ours.actor.cnns[HEIGHT_MAP], ReusingCNN)
    assert not isinstance(theirs.actor.cnns[HEIGHT_MAP], ReusingCNN)
    for model in ("actor", "critic"):
        a, b = getattr(ours, model).state_dict(), getattr(theirs, model).state_dict()
        assert a.keys() == b.keys()
        assert all(torch.equal(a[k], b[k]) for k in a), model


def test_the_encoder_reuses_an_output_only_in_scope_for_the_same_unchanged_input_and_weights():
    torch.manual_seed(0)
    cnn = ReusingCNN(input_dim=(21, 21), input_channels=1, output_channels=[4, 8], kernel_size=[3, 3], max_pool=[True, False])
    x = torch.randn(3, 1, 21, 21)
    first = cnn(x)
    assert cnn(x) is not first and cnn.reused == 0  # no scope: every call computes
    with cnn.reuse():
        a = cnn(x)
        assert cnn(x) is a and cnn.reused == 1
        assert cnn(x.clone()) is not a  # another tensor with the same values
        b = cnn(x)
        x.add_(1.0)  # changed in place: torch bumps its version
        c = cnn(x)
        assert c is not b and not torch.equal(c, b)
        with torch.no_grad():
            cnn[0].weight.mul_(2.0)  # weights changed in place
        d = cnn(x)
        assert d is not c and not torch.equal(d, c)
        with torch.no_grad():
            assert cnn(x) is not d  # another grad mode
    assert cnn._last is None  # the scope's end drops what it kept
    e = cnn(x)
    with cnn.reuse():
        assert cnn(x) is not e  # nothing carried into a new scope


def test_an_observation_buffer_rewritten_between_steps_is_encoded_afresh(alg_env):
    # The adapter's buffers are rewritten through numpy, which torch cannot see; each act() is its
    # own scope, so the second act() on the same TensorDict encodes the new heights.
    alg, env = alg_env
    obs = env.get_observations()
    enc = alg.actor.cnns[HEIGHT_MAP]
    with torch.inference_mode():
        alg.act(obs)
        before = alg.transition.values.clone()
        env._slots[env._cur].obs_np[:, env.proprio_dim :] += 0.5
        alg.act(obs)
        after = alg.transition.values.clone()
        fresh = alg.critic(obs)
    assert enc.reused == 2
    assert not torch.equal(before, after)
    assert torch.equal(after, fresh)


def update_deltas(bf16: bool) -> dict[str, torch.Tensor]:
    """A float32 4-step rollout from seed 0, then one update with the encoder in bf16 or float32:
    the change of every weight."""
    env = RslEnvAdapter(FakeVecEnv(str(STAGE1), 8), device="cpu")
    torch.manual_seed(0)
    alg = build_algorithm(env.get_observations(), env, PpoCfg(), num_steps_per_env=4, device="cpu", encoder_bf16=False)
    before = {k: v.clone() for k, v in alg.actor.state_dict().items()}
    obs = env.get_observations()
    with torch.inference_mode():
        for _ in range(4):
            actions = alg.act(obs)
            obs, rew, dones, extras = env.step(actions)
            alg.process_env_step(obs, rew, dones, extras)
        alg.compute_returns(obs)
    alg.actor.cnns[HEIGHT_MAP].autocast_bf16 = bf16
    alg.update()
    return {k: v - before[k] for k, v in alg.actor.state_dict().items() if v.is_floating_point()}


def test_a_bf16_encoder_update_moves_the_weights_as_a_float32_one_does():
    fp32, bf16 = update_deltas(False), update_deltas(True)
    assert fp32.keys() == bf16.keys()
    moved = [k for k in fp32 if fp32[k].norm() > 0]
    assert any("cnns" in k for k in moved) and any("mlp" in k for k in moved)
    for k in moved:
        rel = ((bf16[k] - fp32[k]).norm() / fp32[k].norm()).item()
        cos = torch.nn.functional.cosine_similarity(bf16[k].flatten(), fp32[k].flatten(), dim=0).item()
        # bfloat16 keeps 8 bits of mantissa (~0.4 % per value). Measured over this update's 20
        # Adam steps: the heads' weight changes within 3.2 % of float32's (cosine >= 0.9995),
        # the encoder's within 21 % (its first conv layer; cosine 0.977), the others 0.01-10 %.
        if "cnns" in k:
            assert rel < 0.30 and cos > 0.96, (k, rel, cos)
        else:
            assert rel < 0.05 and cos > 0.999, (k, rel, cos)


def test_encoder_bf16_setting_resolves_per_device_and_refuses_nonsense():
    from stairdog.config import ConfigError
    from stairdog.models import cpu_has_bf16, resolve_encoder_bf16

    assert resolve_encoder_bf16("auto", "cpu") == cpu_has_bf16()
    assert resolve_encoder_bf16("on", "cpu") and not resolve_encoder_bf16("off", "cpu")
    assert not resolve_encoder_bf16("auto", "cuda")
    with pytest.raises(ConfigError, match="encoder_bf16"):
        resolve_encoder_bf16("yes", "cpu")
    with pytest.raises(ConfigError, match="CPU"):
        resolve_encoder_bf16("on", "cuda")
