"""MCAP files written by `eval --record` read back in Python with the `mcap` package: CRCs valid,
every channel and schema present, every message decodes (protobuf Foxglove schemas, JSON
against its schema's fields, the ROS 2 robot description), and an interrupted eval leaves
readable files."""

from __future__ import annotations

import json
import signal
import subprocess
import time

import numpy as np
import pytest

from eval_support import REPO, eval_binary, recorded_run, run_eval, short_config, untrained_policy
from stairdog.analysis.mcap_read import TOPICS, check_crcs, open_reader, read_episodes

SCHEMAS = {
    "/tf": ("foxglove.FrameTransforms", "protobuf", "protobuf"),
    "/scene": ("foxglove.SceneUpdate", "protobuf", "protobuf"),
    "/goal": ("foxglove.SceneUpdate", "protobuf", "protobuf"),
    "/centerline": ("foxglove.SceneUpdate", "protobuf", "protobuf"),
    "/waypoint": ("foxglove.SceneUpdate", "protobuf", "protobuf"),
    "/joint_states": ("foxglove.JointStates", "protobuf", "protobuf"),
    "/eval/step": ("stairdog.EvalStep", "jsonschema", "json"),
    "/robot_description": ("std_msgs/msg/String", "ros2msg", "cdr"),
}


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    return recorded_run(tmp_path_factory)


def recordings(results):
    files = sorted((results / "mcap").glob("*.mcap"))
    assert [f.name for f in files] == ["spiral_L1.mcap", "spiral_L6.mcap", "straight_L1.mcap", "straight_L6.mcap"]
    return files


def test_every_channel_and_schema_is_present_and_decodes(results):
    urdf = (REPO / "assets" / "go2" / "go2.urdf").read_text()
    for path in recordings(results):
        assert check_crcs(path) > 0
        with open(path, "rb") as f:
            reader = open_reader(f)
            summary = reader.get_summary()
            assert summary is not None and summary.statistics.message_count > 0
            channels = {c.topic: c for c in summary.channels.values()}
            assert sorted(channels) == sorted(TOPICS)
            for topic, (schema, schema_enc, msg_enc) in SCHEMAS.items():
                c = channels[topic]
                s = summary.schemas[c.schema_id]
                assert (s.name, s.encoding, c.message_encoding) == (schema, schema_enc, msg_enc), topic
                assert summary.statistics.channel_message_counts[c.id] > 0, topic
            step_schema = json.loads(summary.schemas[channels["/eval/step"].schema_id].data)
            required = set(step_schema["required"])
            terms = set(step_schema["properties"]["reward_terms"]["required"])
            counts = dict.fromkeys(TOPICS, 0)
            for _, channel, _, obj in reader.iter_decoded_messages():
                counts[channel.topic] += 1
                if channel.topic == "/eval/step":
                    assert set(obj) == required and set(obj["reward_terms"]) == terms
                    assert len(obj["tau_nm"]) == 12
                elif channel.topic == "/robot_description":
                    assert obj == urdf
                elif channel.topic == "/tf":
                    frames = {(t.parent_frame_id, t.child_frame_id) for t in obj.transforms}
                    assert ("world", "base") in frames and ("FL_calf", "FL_foot") in frames
                elif channel.topic == "/joint_states":
                    assert [j.name for j in obj.joints][:3] == ["FL_hip_joint", "FL_thigh_joint", "FL_calf_joint"]
            assert all(n > 0 for n in counts.values()), counts
            assert counts["/scene"] == 2 and counts["/robot_description"] == 1  # --record 2


def test_episodes_read_back_with_their_scene_goal_and_path(results):
    for path in recordings(results):
        episodes = read_episodes(path)
        assert len(episodes) == 2
        for ep in episodes:
            assert len(ep.mesh_indices) > 10 and len(ep.centerline) >= 2
            assert ep.steps[-1]["done"] and ep.end_reason in {"fall", "time_out", "success"}
            assert len(ep.base_xyz) == len(ep.steps) - 1  # no pose for the step that reset the env
            x0, y0, _ = ep.base_xyz[0]
            assert x0 == pytest.approx(-0.5, abs=1e-3) and abs(y0) <= 0.3 + 1e-3  # the paper's start
            t = ep.series("t_s")
            assert t[0] == 0.0 and (t[1:] > t[:-1]).all()
            assert ep.waypoints == []  # no lookahead in configs/eval.toml: the goal is always observed


def test_a_lookahead_run_records_the_observed_waypoint_on_the_centerline_ahead(tmp_path, tmp_path_factory):
    # The goal of a 14 cm spiral is farther than 0.5 m along the stairs from the spawn, so with
    # obs.goal_lookahead_m = 0.5 the policy observes a waypoint from the first step on.
    exe, policy = eval_binary(tmp_path_factory), untrained_policy(tmp_path_factory)
    cfg = short_config(tmp_path, 1.0)
    out = tmp_path / "out"
    proc = run_eval(exe, "--policy", str(policy), "--config", str(cfg), "--episode-s", "0", "--terrain", "spiral",
                    "--levels", "6", "--episodes", "1", "--record", "1", "--seed", "3", "--out", str(out),
                    "--set", "obs.goal_lookahead_m=0.5")
    assert proc.returncode == 0, proc.stderr
    (ep,) = read_episodes(out / "mcap" / "spiral_L6.mcap")
    assert len(ep.waypoints) == len(ep.base_xyz) > 10  # every recorded pose, the spawn's included
    a, b = ep.centerline[:-1, :2], ep.centerline[1:, :2]
    base_at = {round(t, 3): xyz for t, xyz in zip(ep.tf_t_s, ep.base_xyz)}
    gx, gy, _ = ep.goal
    for t, x, y, _ in ep.waypoints:
        # on the centerline polyline ...
        ab, ap = b - a, np.array([x, y]) - a
        u = np.clip((ap * ab).sum(1) / (ab * ab).sum(1), 0.0, 1.0)
        assert np.min(np.hypot(*(ap - u[:, None] * ab).T)) < 1e-3, (t, x, y)
        # ... and nearer the base than the goal is
        bx, by, _ = base_at[round(t, 3)]
        assert np.hypot(x - bx, y - by) < np.hypot(gx - bx, gy - by), t
    # the replay plot takes an episode with waypoints (this checks it renders, not what it draws)
    from stairdog.analysis.replay import plot_episode

    png = plot_episode(ep, tmp_path / "ep.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_an_interrupted_eval_leaves_readable_files(tmp_path, tmp_path_factory):
    exe, policy = eval_binary(tmp_path_factory), untrained_policy(tmp_path_factory)
    cfg = short_config(tmp_path, 20.0)
    out = tmp_path / "out"
    proc = subprocess.Popen(
        [str(exe), "--quiet", "--policy", str(policy), "--config", str(cfg), "--episode-s", "0", "--terrain", "straight,spiral",
         "--episodes", "4", "--record", "2", "--out", str(out)],
        cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    # Wait until the first recording is being written, then interrupt.
    deadline = time.monotonic() + 300
    while not (out / "mcap" / "straight_L1.mcap").exists() and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.05)
    time.sleep(0.5)
    assert proc.poll() is None, "the run ended before it could be interrupted"
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "interrupted" in err
    files = sorted((out / "mcap").glob("*.mcap"))
    assert files
    for f in files:
        check_crcs(f)
        for ep in read_episodes(f):
            assert ep.steps  # each episode has at least its spawn
    assert (out / "metrics.csv").read_text().startswith("terrain,level,")


def test_a_killed_eval_leaves_only_complete_files_and_a_rerun_gives_the_same_numbers(tmp_path, tmp_path_factory):
    exe, policy = eval_binary(tmp_path_factory), untrained_policy(tmp_path_factory)
    cfg = short_config(tmp_path, 2.0)
    args = [str(exe), "--quiet", "--policy", str(policy), "--config", str(cfg), "--episode-s", "0", "--terrain", "straight",
            "--levels", "1-4", "--episodes", "3", "--envs", "3", "--record", "1", "--seed", "2", "--threads", "1"]
    out = tmp_path / "killed"
    proc = subprocess.Popen([*args, "--out", str(out)], cwd=REPO, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 300
    while not (out / "mcap" / "straight_L1.mcap").exists() and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.02)
    assert proc.poll() is None, "the run ended before it could be killed"
    proc.kill()  # SIGKILL: no handler runs
    proc.wait(timeout=60)
    finished = sorted((out / "mcap").glob("*.mcap"))
    assert finished and finished[0].name == "straight_L1.mcap"
    for f in finished:  # every file under a recording's name is complete
        check_crcs(f)
        assert read_episodes(f)
    assert not (out / "metrics.csv").exists() and not (out / "episodes.csv").exists()
    # The rerun into the same folder completes, and matches a run never interrupted.
    for dest in (out, tmp_path / "clean"):
        done = subprocess.run([*args, "--out", str(dest)], cwd=REPO, capture_output=True, text=True, timeout=600)
        assert done.returncode == 0, done.stderr
    for name in ("metrics.csv", "episodes.csv"):
        assert (out / name).read_text() == (tmp_path / "clean" / name).read_text()
    assert sorted(p.name for p in (out / "mcap").glob("*.mcap")) == [f"straight_L{k}.mcap" for k in range(1, 5)]
