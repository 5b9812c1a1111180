"""End-to-end `python -m stairdog.train` on CPU with a tiny budget: the run directory, checkpoints,
resume, Ctrl-C, --init-from, and the errors for bad configs and broken checkpoints."""

from __future__ import annotations

import csv
import dataclasses
import os
import signal
import tomllib
from pathlib import Path

import pytest
import torch

from conftest import ENV_BACKEND, write_config
from fake_env import FakeVecEnv
from stairdog import runs, train
from stairdog.config import load_config
from stairdog.runs import load_checkpoint


def rows(run: Path) -> list[dict[str, str]]:
    with open(run / "metrics.csv", newline="") as f:
        return list(csv.DictReader(f))


def iterations(run: Path) -> list[int]:
    return [int(r["iteration"]) for r in rows(run)]


def actor_weights(path: Path) -> dict[str, torch.Tensor]:
    return load_checkpoint(path)[1]["actor_state_dict"]


def test_tiny_run_writes_a_complete_run_directory(tiny_config, make_env, tmp_path):
    assert train.main(["--config", str(tiny_config), "--run-name", "r"], make_env=make_env) == 0
    run = tmp_path / "runs" / "r"
    assert sorted(p.name for p in (run / "checkpoints").iterdir()) == ["latest.pt", "model_1.pt", "model_2.pt"]
    assert list(run.glob("events.out.tfevents.*"))
    assert (run / "command.txt").read_text().startswith(f"python -m stairdog.train --config {tiny_config}")

    table = rows(run)
    assert [int(r["iteration"]) for r in table] == [1, 2]
    assert [int(r["env_steps"]) for r in table] == [16 * 24, 2 * 16 * 24]
    probe = make_env(str(tiny_config), 1)
    terms = probe.reward_terms
    always = ["perf/env_steps_per_s", "losses/value", "losses/surrogate", "losses/learning_rate",
              "losses/action_std", "curriculum/mean_level", "episode/step_reward"]
    per_episode = ["episode/length_s", "episode/success", "episode/fall", "episode/timeout",
                   "episode/return"] + [f"reward/{t}" for t in terms]
    finite = lambda v: v != "" and float(v) == float(v)  # noqa: E731
    for r in table:
        assert all(finite(r[c]) for c in always), r
        ended = float(r["episode/count"]) > 0  # empty cells in iterations where no episode ended
        assert all(finite(r[c]) == ended for c in per_episode), r
    if ENV_BACKEND == "fake":  # its 20-step episodes end within every 24-step rollout
        assert all(float(r["episode/count"]) > 0 for r in table)
    # Fall causes: a fall has at least one of trunk, head, tilt and off-path, and may have several.
    causes = ["episode/fall_base", "episode/fall_head", "episode/fall_tilt", "episode/fall_off_path"]
    for r in table:
        if float(r["episode/count"]) > 0:
            fall, got = float(r["episode/fall"]), [float(r[c]) for c in causes]
            assert max(got) <= fall + 1e-6 and fall <= sum(got) + 1e-6, r
            assert 0.0 <= float(r["episode/fall_wall"]) <= fall + 1e-6, r
        else:
            assert all(r[c] == "" for c in causes + ["episode/fall_wall"]), r
    # Per-level columns: every ended episode is filed under one level; rates only where some ended.
    levels = probe.num_levels
    for r in table:
        ended = [float(r[f"curriculum/ended_level_{lv}"] or 0) for lv in range(levels)]
        assert sum(ended) == float(r["episode/count"]), r
        for lv, n in enumerate(ended):
            for what in ("success", "fall"):
                cell = r[f"curriculum/{what}_level_{lv}"]
                assert (cell != "") == (n > 0), (lv, what, r)
                assert cell == "" or 0.0 <= float(cell) <= 1.0

    path, ckpt = load_checkpoint(run)
    assert path == run / "checkpoints" / "latest.pt"
    assert ckpt["iteration"] == 2 and ckpt["env_steps"] == 2 * 16 * 24
    assert ckpt["env"]["obs_dim"] == 521 and len(ckpt["env"]["joint_names"]) == 12
    w1, w2 = actor_weights(run / "checkpoints" / "model_1.pt"), actor_weights(path)
    assert any(not torch.equal(w1[k], w2[k]) for k in w1)  # the update changed the policy

    saved = load_config(run / "config.toml")
    assert saved.ppo == load_config(tiny_config).ppo
    assert saved.runner.run_name == "r" and saved.runner.num_envs == 16
    assert "task" in tomllib.loads((run / "config.toml").read_text())  # the env's resolved part is kept


def test_command_line_overrides_win(tiny_config, make_env, tmp_path):
    argv = ["--config", str(tiny_config), "--run-name", "o", "--num-envs", "8", "--max-iterations", "1", "--device", "cpu"]
    assert train.main(argv, make_env=make_env) == 0
    run = tmp_path / "runs" / "o"
    assert iterations(run) == [1] and int(rows(run)[0]["env_steps"]) == 8 * 24
    assert load_config(run / "config.toml").runner.num_envs == 8


def test_per_level_rates_are_written_as_plain_numbers(tiny_config, tmp_path):
    # The fake env's 20-step episodes end in every rollout, so every iteration has per-level rates
    # (the native env's do not within a tiny run). numpy's float64 is a float whose repr is
    # "np.float64(x)": a cell like that is not a number to any CSV reader.
    make = lambda config, n, seed=0, threads=0: FakeVecEnv(config, n, seed=seed, threads=threads)  # noqa: E731
    assert train.main(["--config", str(tiny_config), "--run-name", "f"], make_env=make) == 0
    table = rows(tmp_path / "runs" / "f")
    rates = [r[c] for r in table for c in r if c.startswith(("curriculum/success_level", "curriculum/fall_level"))]
    assert any(cell != "" for cell in rates)
    for cell in rates:
        assert cell == "" or 0.0 <= float(cell) <= 1.0, cell


def test_a_numpy_float_is_written_as_its_number(tmp_path):
    import numpy as np

    path = tmp_path / "m.csv"
    log = runs.CsvLog(path, ["iteration", "a", "b", "c"])
    log.append({"iteration": 1, "a": np.float64(0.25), "b": np.float32(0.5), "c": np.float64("nan")})
    log.close()
    assert path.read_text().splitlines()[1] == "1,0.25,0.5,"


def test_resume_continues_and_drops_csv_rows_after_the_checkpoint(tmp_path, make_env):
    cfg = write_config(tmp_path, runner={"max_iterations": 4, "save_interval": 2})

    def crash_at_3(trainer):
        if trainer.iteration == 3:
            raise RuntimeError("simulated crash")

    with pytest.raises(RuntimeError, match="simulated crash"):
        train.main(["--config", str(cfg), "--run-name", "c"], make_env=make_env, on_iteration=crash_at_3)
    run = tmp_path / "runs" / "c"
    assert iterations(run) == [1, 2, 3]  # row 3 written, but its checkpoint never was
    assert load_checkpoint(run)[1]["iteration"] == 2
    saved_lr = load_checkpoint(run)[1]["optimizer_state_dict"]["param_groups"][0]["lr"]

    seen = []
    rc = train.main(["--resume", str(run)], make_env=make_env, on_iteration=lambda t: seen.append(t.iteration))
    assert rc == 0
    assert seen == [3, 4]
    assert iterations(run) == [1, 2, 3, 4]
    assert [int(r["env_steps"]) for r in rows(run)] == [i * 16 * 24 for i in (1, 2, 3, 4)]
    assert float(rows(run)[2]["wall_s"]) > float(rows(run)[1]["wall_s"])
    assert load_checkpoint(run)[1]["iteration"] == 4
    assert len((run / "command.txt").read_text().splitlines()) == 2  # start + resume
    assert saved_lr > 0


def test_a_csv_from_before_columns_were_added_resumes_with_them_empty(tmp_path):
    path = tmp_path / "metrics.csv"
    path.write_text("iteration,a\n1,0.5\n2,0.7\n3,0.9\n")
    log = runs.CsvLog(path, ["iteration", "a", "b"], keep_through=2)
    log.append({"iteration": 3, "a": 1.0, "b": 2.0})
    log.close()
    assert path.read_text().splitlines() == ["iteration,a,b", "1,0.5,", "2,0.7,", "3,1.0,2.0"]
    # A column added in the middle (a branch with one more reward term): old rows by name.
    runs.CsvLog(path, ["iteration", "a", "new", "b"], keep_through=3).close()
    assert path.read_text().splitlines() == ["iteration,a,new,b", "1,0.5,,", "2,0.7,,", "3,1.0,,2.0"]


def test_a_csv_with_columns_this_run_lacks_keeps_them_after_its_own(tmp_path):
    # A branch without one of its source's reward terms ("a"): the history's values stay, the
    # column follows this run's and is empty in its rows.
    path = tmp_path / "metrics.csv"
    path.write_text("iteration,a,b\n1,0.5,1.5\n2,0.7,1.7\n")
    log = runs.CsvLog(path, ["iteration", "b", "c"], keep_through=2)
    assert log.columns == ["iteration", "b", "c", "a"]
    log.append({"iteration": 3, "b": 2.0, "c": 3.0})
    log.close()
    assert path.read_text().splitlines() == ["iteration,b,c,a", "1,1.5,,0.5", "2,1.7,,0.7", "3,2.0,3.0,"]
    path.write_text("iteration,a,a\n1,0.5,0.5\n")
    with pytest.raises(runs.RunError, match="columns that differ"):
        runs.CsvLog(path, ["iteration", "a"], keep_through=1)


def test_resume_restores_weights_and_optimizer(tiny_config, make_env, tmp_path):
    assert train.main(["--config", str(tiny_config), "--run-name", "w"], make_env=make_env) == 0
    run = tmp_path / "runs" / "w"
    _, ckpt = load_checkpoint(run)
    ran = []
    # A run already at max_iterations, found by name under --runs-dir: loads, then does nothing.
    rc = train.main(["--resume", "w", "--runs-dir", str(tmp_path / "runs")], make_env=make_env, on_iteration=ran.append)
    assert rc == 0 and not ran and iterations(run) == [1, 2]

    from stairdog.runner import Trainer

    env = make_env(str(run / "config.toml"), 16)
    cfg = load_config(run / "config.toml")
    trainer = Trainer(env, cfg.ppo, cfg.runner, "cpu")
    trainer.resume(*load_checkpoint(run))
    assert trainer.iteration == 2 and trainer.env_steps == 2 * 16 * 24
    for k, v in ckpt["actor_state_dict"].items():
        assert torch.equal(trainer.alg.actor.state_dict()[k], v)
    assert trainer.alg.learning_rate == ckpt["optimizer_state_dict"]["param_groups"][0]["lr"]
    assert len(trainer.alg.optimizer.state) > 0  # Adam moments restored, not fresh
    assert len(ckpt["curriculum_levels"]) == 16
    if hasattr(env, "set_levels"):  # the fake has it; the binding not yet (then levels restart)
        assert env.levels().tolist() == ckpt["curriculum_levels"]
    if ENV_BACKEND == "fake":  # it starts every env at level 0, so this restore is not a no-op
        assert any(ckpt["curriculum_levels"])


def test_resume_with_twice_the_envs_repeats_the_checkpointed_levels(tiny_config, make_env, tmp_path):
    assert train.main(["--config", str(tiny_config), "--run-name", "w2"], make_env=make_env) == 0
    run = tmp_path / "runs" / "w2"
    _, ckpt = load_checkpoint(run)
    from stairdog.runner import Trainer

    env = make_env(str(run / "config.toml"), 32)
    if not hasattr(env, "set_levels"):
        pytest.skip("this env backend cannot set levels")
    cfg = load_config(run / "config.toml")
    trainer = Trainer(env, cfg.ppo, dataclasses.replace(cfg.runner, num_envs=32), "cpu")
    trainer.resume(*load_checkpoint(run))
    assert env.levels().tolist() == ckpt["curriculum_levels"] * 2


def test_keyboard_interrupt_saves_a_valid_checkpoint_and_exits_130(tmp_path, make_env):
    cfg = write_config(tmp_path, runner={"max_iterations": 3, "save_interval": 100})

    def interrupt(trainer):
        if trainer.iteration == 1:
            raise KeyboardInterrupt

    rc = train.main(["--config", str(cfg), "--run-name", "k"], make_env=make_env, on_iteration=interrupt)
    assert rc == train.EXIT_INTERRUPTED == 130
    run = tmp_path / "runs" / "k"
    assert load_checkpoint(run)[1]["iteration"] == 1
    assert (run / "checkpoints" / "model_1.pt").is_file()
    assert iterations(run) == [1]
    assert train.main(["--resume", str(run)], make_env=make_env) == 0
    assert iterations(run) == [1, 2, 3]


def test_interrupt_inside_a_rollout_saves_the_last_completed_iteration(tmp_path):
    cfg = write_config(tmp_path, runner={"max_iterations": 3, "save_interval": 100})
    # 24 steps per iteration: step 30 is inside the second rollout.
    make = lambda c, n, seed=0, threads=0: FakeVecEnv(c, n, seed=seed, raise_at_step=30)  # noqa: E731
    assert train.main(["--config", str(cfg), "--run-name", "m"], make_env=make) == 130
    run = tmp_path / "runs" / "m"
    _, ckpt = load_checkpoint(run)
    assert ckpt["iteration"] == 1 and ckpt["env_steps"] == 16 * 24
    assert iterations(run) == [1]


def test_sigint_stops_at_a_safe_point_and_a_second_one_during_the_save_is_held(tmp_path, make_env, monkeypatch):
    cfg = write_config(tmp_path, runner={"max_iterations": 3, "save_interval": 100})
    real_fsync = os.fsync
    fired = []
    before = signal.getsignal(signal.SIGINT)  # SIG_IGN, not the default, under `nohup` or `cmd &`

    def fsync_with_ctrl_c(fd):
        if not fired:  # a second Ctrl-C arriving while the checkpoint is being written
            fired.append(fd)
            os.kill(os.getpid(), signal.SIGINT)
        real_fsync(fd)

    def first_ctrl_c(trainer):
        if trainer.iteration == 1:
            monkeypatch.setattr(runs.os, "fsync", fsync_with_ctrl_c)
            os.kill(os.getpid(), signal.SIGINT)

    rc = train.main(["--config", str(cfg), "--run-name", "s"], make_env=make_env, on_iteration=first_ctrl_c)
    assert rc == 130 and fired
    run = tmp_path / "runs" / "s"
    _, ckpt = load_checkpoint(run)
    assert ckpt["iteration"] == 1
    assert not [p for p in (run / "checkpoints").iterdir() if p.name.startswith(".")]  # no temp files left
    assert signal.getsignal(signal.SIGINT) is before  # handler restored


def test_init_from_copies_the_policy_into_a_fresh_run(tiny_config, make_env, tmp_path):
    assert train.main(["--config", str(tiny_config), "--run-name", "stage1"], make_env=make_env) == 0
    src = tmp_path / "runs" / "stage1"
    _, src_ckpt = load_checkpoint(src)

    from stairdog.runner import Trainer

    cfg = load_config(tiny_config)
    trainer = Trainer(make_env(str(tiny_config), 16), cfg.ppo, cfg.runner, "cpu")
    trainer.init_from(src, critic=True)
    for k, v in src_ckpt["actor_state_dict"].items():
        assert torch.equal(trainer.alg.actor.state_dict()[k], v), k
    for k, v in src_ckpt["critic_state_dict"].items():
        assert torch.equal(trainer.alg.critic.state_dict()[k], v), k
    assert trainer.iteration == 0 and len(trainer.alg.optimizer.state) == 0
    assert trainer.alg.learning_rate == cfg.ppo.learning_rate

    argv = ["--config", str(tiny_config), "--run-name", "stage2", "--init-from", str(src), "--max-iterations", "1"]
    assert train.main(argv, make_env=make_env) == 0
    run2 = tmp_path / "runs" / "stage2"
    assert iterations(run2) == [1]
    assert load_config(run2 / "config.toml").runner.init_from == str(src)


def test_bad_config_key_is_a_clear_error(tmp_path, make_env, capsys):
    cfg = write_config(tmp_path, ppo={"gama": 0.9})
    assert train.main(["--config", str(cfg)], make_env=make_env) == 2
    err = capsys.readouterr().err
    assert "ppo.gama" in err and str(cfg) in err
    assert not (tmp_path / "runs").exists()


def test_corrupt_or_missing_checkpoint_is_a_clear_error(tiny_config, make_env, tmp_path, capsys):
    assert train.main(["--config", str(tiny_config), "--run-name", "x"], make_env=make_env) == 0
    latest = tmp_path / "runs" / "x" / "checkpoints" / "latest.pt"
    latest.write_bytes(latest.read_bytes()[:1000])  # truncated, as by a full disk
    capsys.readouterr()
    assert train.main(["--resume", str(latest.parents[1])], make_env=make_env) == 2
    assert str(latest) in capsys.readouterr().err
    latest.write_bytes(b"not a checkpoint at all")
    assert train.main(["--resume", str(latest.parents[1])], make_env=make_env) == 2
    assert str(latest) in capsys.readouterr().err
    latest.unlink()
    assert train.main(["--resume", str(latest.parents[1])], make_env=make_env) == 2
    assert str(latest) in capsys.readouterr().err
    argv = ["--config", str(tiny_config), "--run-name", "y", "--init-from", str(tmp_path / "nope.pt")]
    assert train.main(argv, make_env=make_env) == 2
    assert "nope.pt" in capsys.readouterr().err


def test_an_existing_run_name_is_refused(tiny_config, make_env, capsys):
    assert train.main(["--config", str(tiny_config), "--run-name", "same", "--max-iterations", "1"], make_env=make_env) == 0
    assert train.main(["--config", str(tiny_config), "--run-name", "same"], make_env=make_env) == 2
    assert "already exists" in capsys.readouterr().err
