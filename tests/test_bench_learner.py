"""`python -m stairdog.bench_learner`: each variant builds what it names, runs real iterations and
reports positive times; bad arguments are refused."""

from __future__ import annotations

import json

import pytest
import torch

import stairdog.runner as runner
from stairdog import bench_learner
from stairdog.models import ReusingCNN

pytest.importorskip("stairdog._native")


def test_each_variant_runs_real_iterations_and_the_table_compares_them_with_the_first(capsys, monkeypatch):
    built = []
    orig = runner.build_algorithm  # what the trainer calls

    def spy(*args, **kwargs):
        alg = orig(*args, **kwargs)
        enc = alg.actor.cnns["height_map"]
        second_conv = [m for m in enc if isinstance(m, torch.nn.Conv2d)][1]  # the first has one input channel
        bf16 = getattr(enc, "autocast_bf16", False)
        built.append((isinstance(enc, ReusingCNN), second_conv.weight.is_contiguous(memory_format=torch.channels_last), bf16))
        return alg

    monkeypatch.setattr(runner, "build_algorithm", spy)
    args = ["--num-envs", "4", "--threads", "1", "--iterations", "1", "--warmup", "0"]
    assert bench_learner.main([*args, "--json"]) == 0
    runs = json.loads(capsys.readouterr().out)
    assert [r["variant"] for r in runs] == ["rsl_rl", "reuse", "channels_last", "both", "bf16"]
    assert built == [(False, False, False), (True, False, False), (False, True, False), (True, True, False), (True, True, True)]
    for r in runs:
        assert r["rollout_s"] > 0 and r["update_s"] > 0
        assert r["env_steps_per_s"] == pytest.approx(24 * 4 / (r["rollout_s"] + r["update_s"]))
    assert bench_learner.main([*args, "--variants", "ours"]) == 0
    table = capsys.readouterr().out
    assert "| rsl_rl |" in table and "| both |" in table and "| bf16 |" in table and "| reuse |" not in table
    assert "vs both" in table and table.count("1.00x") >= 2  # rsl_rl vs first, both vs both


def test_bad_counts_are_refused():
    with pytest.raises(SystemExit):
        bench_learner.parse_args(["--iterations", "0"])
    with pytest.raises(SystemExit):
        bench_learner.parse_args(["--num-envs", "0"])


def test_two_configs_run_each_variant_on_each_and_compare_with_the_first(capsys):
    a, b = "policies/stage1_pyramid/cpu_stage1.toml", "configs/stage1_pyramid_b_10ms.toml"
    args = ["--num-envs", "4", "--threads", "1", "--iterations", "1", "--warmup", "0", "--variants", "both"]
    assert bench_learner.main([*args, "--config", a, "--config", b, "--json"]) == 0
    runs = json.loads(capsys.readouterr().out)
    assert [(r["variant"], r["config"]) for r in runs] == [("both", a), ("both", b)]
    steps = {a: 24, b: 48}  # num_steps_per_env of each config
    for r in runs:
        assert r["env_steps_per_s"] == pytest.approx(steps[r["config"]] * 4 / (r["rollout_s"] + r["update_s"]))
    assert bench_learner.main([*args, "--config", a, "--config", b]) == 0
    table = capsys.readouterr().out
    assert f"| both | {a} |" in table and f"| both | {b} |" in table
