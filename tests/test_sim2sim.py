"""stairdog.sim2sim: MuJoCo under eval's protocol. The frozen-state check (one state placed in
both simulators gives the same observation, segment by segment), the robot standing in MuJoCo,
a short cell end to end with its reports, and clear errors for bad state dicts."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.binding

mujoco = pytest.importorskip("mujoco", reason="sim2sim needs the bench extra (mujoco)")

from stairdog import _native  # noqa: E402
from stairdog import sim2sim  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
POLICY = ROOT / "policies" / "stage1_pyramid.onnx"
FALLBACK = str(ROOT / "configs" / "eval.toml")
OPTS = sim2sim.PhysicsOptions()

# Largest difference allowed per observation segment between the Rapier state and the same state
# placed in MuJoCo and read back: float32 rounding of the velocities and frames, and the feet's
# forward kinematics (f32 in Rapier, f64 in MuJoCo) for the foot-height samples.
TOLERANCE = {
    "base_lin_vel": 1e-5,
    "base_ang_vel": 1e-5,
    "projected_gravity": 1e-6,
    "joint_pos": 1e-6,
    "joint_vel": 1e-5,
    "last_action": 0.0,
    "goal": 1e-5,
    "foot_heights": 1e-4,
    "height_grid": 1e-5,
}


def cell(terrain: str = "straight", level: int = 2, episodes: int = 2, episode_s: float = 20.0) -> _native.Sim2SimCell:
    return _native.Sim2SimCell(str(POLICY), terrain, level, episodes=episodes, episode_s=episode_s, fallback_config=FALLBACK)


def full_state(s: dict) -> dict:
    """A state dict completed with zero torques, accelerations, power and no contacts."""
    out = dict(s)
    z12 = np.zeros(12, dtype=np.float32)
    out.update(tau=z12, qdd=z12, power_w=0.0, abs_power_w=0.0, tau_sq=0.0, base=False, head=False, wall=False)
    for k in ("feet", "calves", "thighs", "hips"):
        out[k] = np.zeros(4, dtype=bool)
    return out


def place_and_read(c: _native.Sim2SimCell, state: dict) -> dict:
    robot = sim2sim.MujocoRobot(sim2sim.Scene(c, 0, OPTS))
    robot.place(state)
    return robot.read()


@pytest.mark.parametrize("terrain", ["straight", "spiral"])
def test_a_frozen_state_gives_the_same_observation_in_both_simulators(terrain: str) -> None:
    c = cell(terrain)
    spawn = c.state(0)
    moving = dict(spawn)
    moving["lin_vel_w"] = np.array([0.42, -0.17, 0.08], dtype=np.float32)
    moving["ang_vel_w"] = np.array([0.3, -0.55, 0.9], dtype=np.float32)
    moving["qd"] = np.linspace(-3.0, 3.0, 12, dtype=np.float32)
    for name, state, want in [("spawn", spawn, c.observe(0)), ("moving", moving, c.observe_state(0, full_state(moving)))]:
        got = c.observe_state(0, full_state(place_and_read(c, state)))
        for seg, off, size in c.obs_layout:
            err = float(np.max(np.abs(got[off : off + size] - want[off : off + size])))
            assert err <= TOLERANCE[seg], f"{terrain} {name}: {seg} differs by {err:.2e}"


def test_mujoco_reads_back_the_velocities_it_was_given_in_the_world_frame() -> None:
    c = cell()
    s = dict(c.state(0))
    s["lin_vel_w"] = np.array([0.5, 0.2, -0.1], dtype=np.float32)
    s["ang_vel_w"] = np.array([0.1, 0.7, -0.4], dtype=np.float32)
    back = place_and_read(c, s)
    np.testing.assert_allclose(back["lin_vel_w"], s["lin_vel_w"], atol=1e-6)
    np.testing.assert_allclose(back["ang_vel_w"], s["ang_vel_w"], atol=1e-6)
    np.testing.assert_allclose(back["foot_pos"], s["foot_pos"], atol=5e-5)


def test_the_robot_stands_in_mujoco_on_the_default_pose() -> None:
    c = cell("straight", 1)
    robot = sim2sim.MujocoRobot(sim2sim.Scene(c, 0, OPTS))
    robot.place(c.state(0))
    targets = c.targets(np.zeros(12, dtype=np.float32))
    for _ in range(150):  # 3 s: the drop from the spawn clearance and a slow sway settle
        s = robot.control_step(c, targets)
    ground = c.height_at(0, float(s["base_pos"][0]), float(s["base_pos"][1]))
    assert s["base_pos"][2] - ground > 0.25, s["base_pos"]
    assert s["feet"].all() and not (s["base"] or s["head"] or s["calves"].any())
    assert float(np.abs(s["lin_vel_w"]).max()) < 0.02


def test_a_control_step_reports_the_state_it_ends_in_not_the_one_before_its_last_mujoco_step() -> None:
    c = cell("straight", 2)
    robot = sim2sim.MujocoRobot(sim2sim.Scene(c, 0, OPTS))
    robot.place(c.state(0))
    targets = c.targets(np.linspace(-0.8, 0.8, 12, dtype=np.float32))
    for _ in range(5):  # joints swinging: feet and base moving
        s = robot.control_step(c, targets)
    fresh = sim2sim.MujocoRobot(robot.scene)
    fresh.data.qpos[:] = robot.data.qpos
    fresh.data.qvel[:] = robot.data.qvel
    mujoco.mj_forward(robot.scene.model, fresh.data)
    want = fresh.read()
    assert float(np.abs(s["qd"]).max()) > 1.0, "the legs move"
    for key in ("base_pos", "foot_pos", "lin_vel_w", "ang_vel_w"):
        np.testing.assert_allclose(s[key], want[key], atol=1e-6, err_msg=key)
    np.testing.assert_allclose(robot.body_poses(), fresh.body_poses(), atol=1e-6)


def test_a_short_cell_runs_end_to_end_and_writes_evals_reports(tmp_path: Path) -> None:
    c = cell("straight", 2, episodes=2, episode_s=1.0)
    done: list[int] = []
    result = json.loads(sim2sim.run_cell(_native.OnnxPolicy(str(POLICY)), c, OPTS, lambda: done.append(1)))
    assert result["episodes"] == 2 and len(done) == 2
    assert result["falls"] + result["timeouts"] + round(result["success_rate"] * 2) == 2
    table = _native.write_sim2sim([c], str(tmp_path), json.dumps({"simulator": "MuJoCo"}))
    assert "straight" in table
    doc = json.loads((tmp_path / "metrics.json").read_text())
    assert doc["simulator"] == "MuJoCo" and doc["cells"][0]["episodes"] == 2
    rows = sim2sim.read_metrics(tmp_path / "metrics.csv")
    cmp = sim2sim.compare_markdown(rows, rows)
    assert "| straight | 2 |" in cmp and "+0.0" in cmp


def test_a_cell_has_the_same_starts_and_goals_for_the_same_seed() -> None:
    a, b = cell("lshaped", 3, episodes=3), cell("lshaped", 3, episodes=3)
    for i in range(3):
        assert a.goal(i) == b.goal(i)
        np.testing.assert_array_equal(a.state(i)["base_pos"], b.state(i)["base_pos"])
    assert len({a.goal(i) for i in range(3)}) == 3, "each episode has its own goal"


def test_bad_state_dicts_and_steps_are_clear_errors() -> None:
    c = cell(episodes=1, episode_s=0.04)
    a = np.zeros(12, dtype=np.float32)
    s = full_state(c.state(0))
    with pytest.raises(KeyError, match="power_w"):
        c.step(0, a, {k: v for k, v in s.items() if k != "power_w"})
    with pytest.raises(ValueError, match=r"state\[\"q\"\].*shape \[12\]"):
        c.step(0, a, {**s, "q": np.zeros(11, dtype=np.float32)})
    with pytest.raises(ValueError, match="non-finite action"):
        c.step(0, np.full(12, np.nan, dtype=np.float32), s)
    with pytest.raises(IndexError, match="out of range"):
        c.state(5)
    with pytest.raises(ValueError, match="have not run"):
        c.finish()
    c.step(0, a, s)
    c.step(0, a, s)
    assert c.is_done()
    with pytest.raises(ValueError, match="no more steps"):
        c.step(0, a, s)
    c.finish()
    with pytest.raises(RuntimeError, match="finished"):
        c.state(0)


def test_timestep_must_divide_the_control_step() -> None:
    with pytest.raises(ValueError, match="does not divide"):
        sim2sim.PhysicsOptions(timestep_s=0.003).substeps(0.02)
    assert sim2sim.PhysicsOptions(timestep_s=0.001).substeps(0.02) == 20


def test_a_recorded_cell_replays_mujocos_own_trajectory_with_evals_topics(tmp_path: Path) -> None:
    pytest.importorskip("mcap", reason="reading MCAP needs the analysis extra")
    from stairdog.analysis.mcap_read import read_episodes

    c = cell("straight", 2, episodes=2, episode_s=1.0)
    path = tmp_path / "mcap" / "straight_L2.mcap"
    c.record(str(path), 2)
    with pytest.raises(ValueError, match="already recording"):
        c.record(str(path), 1)
    policy = _native.OnnxPolicy(str(POLICY))
    base: dict[int, list[np.ndarray]] = {}
    for i in range(c.num_envs):
        while c.remaining(i) > 0:
            g = c.episode_index(i)
            robot = sim2sim.MujocoRobot(sim2sim.Scene(c, i, OPTS))
            robot.place(c.state(i))
            base[g] = [c.state(i)["base_pos"]]
            obs = c.observe(i)
            while True:
                a = np.ascontiguousarray(policy.act(obs[None].astype(np.float32))[0])
                s = robot.control_step(c, c.targets(a))
                assert c.records(i)
                with pytest.raises(ValueError, match="body poses"):
                    c.step(i, a, s)
                s["bodies"] = robot.body_poses()
                obs, _, terminated, truncated, _ = c.step(i, a, s)
                if terminated or truncated:
                    break
                base[g].append(s["base_pos"])
    c.finish()
    assert c.recording == path and path.exists()
    episodes = read_episodes(path)
    assert len(episodes) == 2
    for g, ep in enumerate(episodes):
        assert (ep.terrain, ep.level) == ("straight", 2) and len(ep.steps) > 0
        got, want = np.array(ep.base_xyz), np.array(base[g])
        assert got.shape == want.shape and len(want) > 10, (got.shape, want.shape)
        np.testing.assert_allclose(got, want, atol=1e-6)
        assert np.abs(want[-1] - want[0]).max() > 0.01, "the robot moved in MuJoCo"
