"""`python -m stairdog.campaign`: a campaign carried across a Ctrl-C, a fresh clone (only the
committed snapshot left) and a SIGKILL is one run: contiguous iterations and env steps in one
metrics.csv, the learning rate and curriculum levels carried on, one session row per start."""

from __future__ import annotations

import csv
import os
import shutil
import signal
import sys
import time
import tomllib
from pathlib import Path

import pytest

from stairdog import campaign
from stairdog.campaign import CampaignError, Paths, load_campaign, metrics_through
from stairdog.runs import load_checkpoint

REPO = Path(__file__).resolve().parents[1]
STEPS_PER_IT = 4 * 8


def rows(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


def make_repo(root: Path) -> Paths:
    (root / "campaigns").mkdir(parents=True)
    (root / "configs").mkdir()
    (root / "configs" / "tiny.toml").write_text(
        f'base = "{REPO / "configs" / "stage1_pyramid_b.toml"}"\n'
        "[task]\nvariants_per_level = 1\n"
        "[ppo]\nnum_mini_batches = 1\nnum_learning_epochs = 1\n"
        "[runner]\nnum_envs = 4\nnum_steps_per_env = 8\nsave_interval = 1\nthreads = 1\nprogress_bar = false\n"
    )
    (root / "campaigns" / "t.toml").write_text(
        'config = "configs/tiny.toml"\nrun = "t"\nsnapshot = "policies/t/campaign"\nthreads = 1\nnice = 0\n'
        "milestone_env_steps = 96\n"
    )
    return Paths(root, load_campaign("t", root))


def wait_for(cond, what: str, timeout_s: float = 240.0) -> None:
    t0 = time.monotonic()
    while not cond():
        if time.monotonic() - t0 > timeout_s:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.2)


def ckpt_iteration(path: Path) -> int:
    try:
        return int(load_checkpoint(path)[1]["iteration"])
    except Exception:
        return -1


def test_a_campaign_is_one_run_across_ctrl_c_fresh_clone_and_sigkill(tmp_path):
    p = make_repo(tmp_path / "repo")
    start = lambda: campaign.start(p, budget_s=600, nice=3, threads=1, python=sys.executable)  # noqa: E731

    # 1. Fresh start, then `stop` (one SIGINT): the trainer saves the iteration it completed.
    # A kernel with scheduler autogroups that shows them and lets us set them (writing our own
    # group's niceness back unchanged tells): the detached trainer's group is niced too.
    own = campaign.autogroup_nice()
    settable = own is not None and campaign.set_autogroup_nice(own)
    proc = start()
    if settable:
        assert campaign.autogroup_nice(f"/proc/{proc.pid}/autogroup") == 3
    wait_for(lambda: ckpt_iteration(p.run.latest) >= 3, "3 iterations")
    assert campaign.stop(p)
    assert proc.wait() == 130
    it1 = ckpt_iteration(p.run.latest)
    assert [int(r["iteration"]) for r in rows(p.run.metrics)] == list(range(1, it1 + 1))

    # 2. Snapshot, then a fresh clone: nothing but the snapshot is left of the run.
    info = campaign.snapshot(p)
    assert info["iteration"] == it1 and info["env_steps"] == it1 * STEPS_PER_IT
    for name in ("latest.pt", "metrics.csv", "config.toml", "command.txt", "sessions.csv", "curve.png", "README.md"):
        assert (p.snap / name).is_file(), name
    # The first checkpoint at or past each multiple of 96 env steps (3 iterations).
    want = sorted(f"model_{3 * k}.pt" for k in range(1, it1 * STEPS_PER_IT // 96 + 1))
    assert sorted(f.name for f in (p.snap / "milestones").iterdir()) == want
    _, snap_ckpt = load_checkpoint(p.snap / "latest.pt")
    shutil.rmtree(p.root / "runs")
    proc = start()
    wait_for(lambda: ckpt_iteration(p.run.latest) >= it1 + 2, "2 iterations after the restore")
    # 3. SIGKILL the trainer right after a checkpoint: no chance to save or tidy up.
    os.kill(campaign.trainer_pid(proc.pid), signal.SIGKILL)
    proc.wait()
    it2 = ckpt_iteration(p.run.latest)
    assert it2 >= it1 + 2

    # 4. Continue locally: the rows past the last checkpoint are dropped, the run goes on.
    proc = start()
    wait_for(lambda: ckpt_iteration(p.run.latest) >= it2 + 2, "2 iterations after the SIGKILL")
    assert campaign.stop(p)
    proc.wait()
    end = ckpt_iteration(p.run.latest)
    body = rows(p.run.metrics)
    assert [int(r["iteration"]) for r in body] == list(range(1, end + 1))
    assert [int(r["env_steps"]) for r in body] == [i * STEPS_PER_IT for i in range(1, end + 1)]
    sessions = rows(p.sessions)
    assert [int(s["start_iteration"]) for s in sessions] == [0, it1, it2]
    assert len(p.run.command.read_text().splitlines()) == 3

    # The restored run took the snapshot's learning rate and levels, not fresh ones: the first
    # update after the restore moves the adaptive rate by at most one factor of 1.5 from it.
    lr_snap = snap_ckpt["optimizer_state_dict"]["param_groups"][0]["lr"]
    lr_next = float(body[it1]["losses/learning_rate"])
    assert any(abs(lr_next - lr_snap * f) <= 1e-9 for f in (1 / 1.5, 1.0, 1.5)), (lr_snap, lr_next)
    assert float(body[it1 - 1]["losses/learning_rate"]) == pytest.approx(lr_snap)
    _, ckpt2 = load_checkpoint(p.run.checkpoints / f"model_{it1 + 1}.pt")
    assert len(ckpt2["curriculum_levels"]) == 4
    # A second snapshot, after the fresh clone, keeps one milestone per multiple of 96 steps.
    campaign.snapshot(p)
    kept = sorted(int(f.stem.split("_")[1]) for f in (p.snap / "milestones").glob("model_*.pt"))
    multiples = [it * STEPS_PER_IT // 96 for it in kept]
    assert len(set(multiples)) == len(multiples) and kept[0] == 3, kept


def test_metrics_through_keeps_complete_rows_up_to_the_checkpoint(tmp_path):
    f = tmp_path / "metrics.csv"
    f.write_text("iteration,env_steps\n1,10\n2,20\n3,30\n4,4")  # row 4 half written
    assert metrics_through(f, 3) == "iteration,env_steps\n1,10\n2,20\n3,30\n"
    assert metrics_through(f, 2) == "iteration,env_steps\n1,10\n2,20\n"


def test_bad_campaign_files_are_clear_errors(tmp_path):
    (tmp_path / "campaigns").mkdir()
    with pytest.raises(CampaignError, match="no --campaign given"):
        load_campaign(None, tmp_path)
    with pytest.raises(CampaignError, match="no campaign 'x'"):
        load_campaign("x", tmp_path)
    bad = {
        "typo": ('config = "c"\nrun = "r"\nsnapshot = "s"\nbudget = 5\n', "unknown key"),
        "missing": ('config = "c"\nrun = "r"\n', "missing key.*snapshot"),
        "type": ('config = "c"\nrun = "r"\nsnapshot = "s"\nthreads = "2"\n', "threads = '2' must be a int"),
        "range": ('config = "c"\nrun = "r"\nsnapshot = "s"\nbudget_s = 0\n', "budget_s must be >= 1"),
    }
    for name, (text, msg) in bad.items():
        (tmp_path / "campaigns" / f"{name}.toml").write_text(text)
        with pytest.raises(CampaignError, match=msg):
            load_campaign(name, tmp_path)


def test_snapshot_without_a_checkpoint_is_refused_and_a_reused_pid_is_not_a_trainer(tmp_path):
    p = make_repo(tmp_path / "repo")
    with pytest.raises(CampaignError, match="no checkpoint"):
        campaign.snapshot(p)
    p.state.mkdir(parents=True)
    p.pid_file.write_text(f"{os.getpid()}\n")  # alive, but pytest, not a trainer
    assert campaign.running_pid(p) is None
    p.pid_file.write_text("999999999\n")  # no such process
    assert campaign.running_pid(p) is None


def test_autogroup_nice_reads_the_group_and_nothing_from_an_empty_or_missing_file(tmp_path):
    f = tmp_path / "autogroup"
    f.write_text("/autogroup-59 nice 7\n")
    assert campaign.autogroup_nice(str(f)) == 7
    f.write_text("")  # what a sandboxed /proc showed on CI
    assert campaign.autogroup_nice(str(f)) is None
    assert not campaign.set_autogroup_nice(3, str(f))
    assert f.read_text() == ""
    assert campaign.autogroup_nice(str(tmp_path / "missing")) is None


def test_a_branch_continues_the_source_at_its_iteration_with_only_its_config_keys_changed(tmp_path):
    p = make_repo(tmp_path / "repo")
    (p.root / "configs" / "tiny_b.toml").write_text('base = "tiny.toml"\n[reward.weights]\ngoal_distance_precise_tanh = 2.0\n')
    (p.root / "campaigns" / "b.toml").write_text(
        'config = "configs/tiny_b.toml"\nrun = "b"\nsnapshot = "policies/b/campaign"\nthreads = 1\nnice = 0\n'
    )
    b = Paths(p.root, load_campaign("b", p.root))
    with pytest.raises(CampaignError, match="no checkpoint"):
        campaign.branch(b, p)
    proc = campaign.start(p, budget_s=600, nice=0, threads=1, python=sys.executable)
    wait_for(lambda: ckpt_iteration(p.run.latest) >= 4, "4 iterations")
    assert campaign.stop(p)
    proc.wait()
    with pytest.raises(CampaignError, match="no checkpoint of iteration 999"):
        campaign.branch(b, p, at=999)

    # A run written before a config key existed lacks it; the key at its default is no difference.
    src_text = p.run.config.read_text()
    assert "speed_soft_limit_mps = 1.0\n" in src_text
    p.run.config.write_text(src_text.replace("speed_soft_limit_mps = 1.0\n", ""))
    info = campaign.branch(b, p, at=2)
    assert info["iteration"] == 2 and info["env_steps"] == 2 * STEPS_PER_IT
    assert info["differs"] == ["reward.weights.goal_distance_precise_tanh: '-' -> 2.0"]  # weight 0: not written
    _, src2 = load_checkpoint(p.run.checkpoints / "model_2.pt")
    _, got = load_checkpoint(b.run.latest)
    assert got["iteration"] == 2 and got["curriculum_levels"] == src2["curriculum_levels"]
    assert [int(r["iteration"]) for r in rows(b.run.metrics)] == [1, 2]
    assert "goal_distance_precise_tanh" in b.run.command.read_text()
    with pytest.raises(CampaignError, match="already exists"):
        campaign.branch(b, p, at=2)

    # `start` continues the branch from iteration 2 under its own config.
    proc = campaign.start(b, budget_s=600, nice=0, threads=1, python=sys.executable)
    wait_for(lambda: ckpt_iteration(b.run.latest) >= 4, "2 iterations of the branch")
    assert campaign.stop(b)
    proc.wait()
    body = rows(b.run.metrics)
    assert [int(r["iteration"]) for r in body][:4] == [1, 2, 3, 4]
    src_rows = rows(p.run.metrics)[:2]  # the shared history, under the source's columns
    assert [{k: r[k] for k in src_rows[0]} for r in body[:2]] == src_rows
    assert body[0]["reward/goal_distance_precise_tanh"] == ""
    # The continued run kept the branch's config (the trainer rewrites it from the env's own).
    doc = tomllib.loads(b.run.config.read_text())
    assert doc["reward"]["weights"]["goal_distance_precise_tanh"] == 2.0 and doc["runner"]["run_name"] == "b"


def test_adopt_takes_back_a_chunk_trained_elsewhere_and_drops_the_local_progress_since_the_copy(tmp_path):
    import subprocess

    p = make_repo(tmp_path / "repo")
    proc = campaign.start(p, budget_s=600, nice=0, threads=1, python=sys.executable)
    wait_for(lambda: ckpt_iteration(p.run.latest) >= 3, "3 iterations")
    assert campaign.stop(p)
    proc.wait()
    copied = ckpt_iteration(p.run.latest)

    # The GPU host's copy: the run folder's files, continued there with other envs.
    host = tmp_path / "host" / "t"
    (host / "checkpoints").mkdir(parents=True)
    for name in ("config.toml", "metrics.csv", "command.txt"):
        shutil.copyfile(p.run.root / name, host / name)
    shutil.copyfile(p.run.latest, host / "checkpoints" / "latest.pt")
    out = subprocess.run(
        [sys.executable, "-m", "stairdog.train", "--resume", str(host), "--num-envs", "8", "--threads", "1",
         "--max-iterations", str(copied + 3)],
        capture_output=True, text=True, timeout=600,
    )
    assert out.returncode == 0, out.stderr
    back = tmp_path / "out" / "t"
    back.mkdir(parents=True)
    shutil.copyfile(host / "checkpoints" / "latest.pt", back / "latest.pt")
    shutil.copyfile(host / "metrics.csv", back / "metrics.csv")

    # Meanwhile the local run went on from the copy.
    proc = campaign.start(p, budget_s=600, nice=0, threads=1, python=sys.executable)
    wait_for(lambda: ckpt_iteration(p.run.latest) >= copied + 1, "local progress")
    local_extra = {f.name for f in p.run.checkpoints.glob("model_*.pt") if campaign._iteration(f.name) > copied}
    assert local_extra

    # A chunk of another run is refused, and the local trainer keeps running.
    other = tmp_path / "other"
    other.mkdir()
    shutil.copyfile(back / "latest.pt", other / "latest.pt")
    text = (back / "metrics.csv").read_text().splitlines()
    header, body = text[0], text[1:]
    steps_col = header.split(",").index("env_steps")
    bent = [",".join(c if i != steps_col else str(int(float(c)) + 1) for i, c in enumerate(line.split(","))) for line in body]
    (other / "metrics.csv").write_text("\n".join([header, *bent]) + "\n")
    with pytest.raises(CampaignError, match="does not continue"):
        campaign.adopt(p, other)
    assert campaign.running_pid(p) is not None

    info = campaign.adopt(p, back, machine_text="test host")
    proc.wait()
    assert campaign.running_pid(p) is None
    assert info["from_iteration"] == copied and info["iteration"] == copied + 3 and info["num_envs"] == 8
    assert set(info["dropped"]) >= local_extra
    assert ckpt_iteration(p.run.latest) == copied + 3
    assert (p.run.checkpoints / f"model_{copied + 3}.pt").is_file()
    assert not any(campaign._iteration(f.name) in range(copied + 1, copied + 3) for f in p.run.checkpoints.glob("model_*.pt"))
    assert rows(p.run.metrics) == rows(back / "metrics.csv")
    last = rows(p.sessions)[-1]
    assert last["machine"] == "test host" and int(last["start_iteration"]) == copied and last["threads"] == "1"
    assert f"iterations {copied + 1}-{copied + 3} trained on test host (8 envs" in p.run.command.read_text()
    # The adopted chunk is in the snapshot already, ready to commit.
    assert info["snapshot"] == str(p.snap)
    assert ckpt_iteration(p.snap / "latest.pt") == copied + 3
    assert rows(p.snap / "metrics.csv") == rows(back / "metrics.csv")
    assert rows(p.snap / "sessions.csv")[-1]["machine"] == "test host"

    # `start` continues from the adopted checkpoint at the run's own envs: one unbroken metrics.csv.
    proc = campaign.start(p, budget_s=600, nice=0, threads=1, python=sys.executable)
    wait_for(lambda: ckpt_iteration(p.run.latest) >= copied + 4, "an iteration past the chunk")
    assert campaign.stop(p)
    proc.wait()
    its = [int(r["iteration"]) for r in rows(p.run.metrics)]
    assert its == list(range(1, its[-1] + 1))
    steps = [int(float(r["env_steps"])) for r in rows(p.run.metrics)]
    assert steps[copied + 3] - steps[copied + 2] == STEPS_PER_IT  # back to 4 envs x 8 steps
    assert steps[copied + 2] - steps[copied + 1] == 2 * STEPS_PER_IT  # the chunk's 8 envs


def test_a_chunks_start_is_where_whole_rows_part_even_with_equal_env_steps():
    row = lambda it, steps, r: {"iteration": str(it), "env_steps": str(steps), "reward": r}  # noqa: E731
    shared = [row(1, 32, "0.1"), row(2, 64, "0.2")]
    # The local run and the chunk both went on with the same envs: same env steps, other rewards.
    ours = shared + [row(3, 96, "0.31"), row(4, 128, "0.41")]
    theirs = shared + [row(3, 96, "0.35"), row(4, 128, "0.45"), row(5, 160, "0.5")]
    assert campaign.shared_history_end(ours, theirs) == 2
    assert campaign.shared_history_end(ours, shared) == 2
    assert campaign.shared_history_end([], theirs) == 0
    assert campaign.shared_history_end([row(1, 32, "0.9")], theirs) == 0
