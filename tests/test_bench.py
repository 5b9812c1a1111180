"""`python -m stairdog.bench`: the `SimBatch` binding's contract, our side of the benchmark, and
(where mujoco is installed) the MuJoCo side-by-side on a tiny run: both engines step the same
robots from the same states and neither loses one."""

from __future__ import annotations

import json
import sys

import numpy as np
import pytest

from stairdog import bench

SimBatch = pytest.importorskip("stairdog._native").SimBatch


def test_sim_batch_has_the_training_settings_and_the_bench_scenario():
    sim = SimBatch(3, 1, "stairs")
    assert (sim.num_worlds, sim.num_threads, sim.terrain, sim.gait) == (3, 1, "stairs", "march")
    assert (sim.dt_s, sim.decimation, sim.kp, sim.kd) == pytest.approx((0.005, 4, 25.0, 0.5))
    assert sim.torque_saturation_nm == pytest.approx(23.5)
    assert sim.effort_limits.tolist() == pytest.approx([23.7, 23.7, 45.43] * 4)
    assert sim.joint_names[:3] == ["FL_hip_joint", "FL_thigh_joint", "FL_calf_joint"]
    assert sim.base_pos().shape == (3, 3) and sim.joint_pos().shape == (3, 12)
    # Stair starts: trunk pitched up the stairs (nose up is a negative rotation about y).
    quat = sim.base_quat()
    assert quat.shape == (3, 4) and np.all(quat[:, 1] < -0.1) and np.allclose(np.linalg.norm(quat, axis=1), 1)
    boxes = sim.terrain_boxes()
    assert len(boxes) == 11  # the floor slab and ten steps
    half, pos, _ = boxes[-1]
    assert pos[2] + half[2] == pytest.approx(1.0)  # the top step is 10 x 0.10 m high
    assert len(SimBatch(1, 1, "flat").terrain_boxes()) == 1


def test_sim_batch_rejects_bad_arguments_with_value_errors():
    sim = SimBatch(2, 1, "flat")
    with pytest.raises(ValueError, match=r"shape \[2, 12\]"):
        sim.step(np.zeros((3, 12), np.float32))
    with pytest.raises(ValueError, match="float32"):
        sim.step(np.zeros((2, 12)))
    with pytest.raises(ValueError, match="C-contiguous"):
        sim.step(np.zeros((12, 2), np.float32).T)
    with pytest.raises(ValueError, match="shape"):
        sim.is_down(np.zeros((2, 2), np.float32))
    with pytest.raises(ValueError, match="ramp"):
        SimBatch(1, 1, "ramp")
    with pytest.raises(ValueError, match="gait"):
        SimBatch(1, 1, "flat", "gallop")
    with pytest.raises(ValueError, match="worlds"):
        SimBatch(0, 1)
    with pytest.raises(ValueError, match="threads"):
        SimBatch(1, 0)


def test_marching_on_the_stairs_keeps_every_robot_up():
    sim = SimBatch(4, 2, "stairs")
    start = sim.base_pos()
    for k in range(25):
        assert sim.step(sim.targets(k)) == 0
    assert not sim.fallen().any() and not sim.is_down(sim.base_pos()).any()
    # Still on the stairs (each start has its own step; settling moves the robots less than a
    # tread back).
    assert np.all(np.abs(sim.base_pos()[:, :2] - start[:, :2]) < 0.3)
    # A base 5 cm above the floor, in front of the stairs, is down.
    assert sim.is_down(np.array([[0.0, 0.0, 0.05]], np.float32)).tolist() == [True]


def test_targets_follow_the_gait_with_a_phase_per_world():
    sim = SimBatch(2, 1, "flat", "stand")
    assert np.allclose(sim.targets(0), sim.targets(7))
    assert np.allclose(sim.targets(0)[0], sim.targets(0)[1])
    trot = SimBatch(2, 1, "flat")
    assert trot.gait == "trot" and not np.allclose(trot.targets(3)[0], trot.targets(3)[1])


def test_our_side_alone_reports_a_positive_rate_and_no_fall(capsys):
    assert bench.main(["--worlds", "3", "--threads", "1", "--steps", "5", "--warmup", "2", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    (ours,) = report["results"]
    assert ours["engine"].startswith("stairdog") and ours["physics_steps_per_s"] > 0
    assert ours["physics_steps_per_s"] == pytest.approx(4 * ours["control_steps_per_s"])
    assert (ours["fallen"], ours["non_finite"], ours["control_steps"]) == (0, 0, 5)


def test_missing_mujoco_says_how_to_install_it(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "mujoco", None)  # makes `import mujoco` fail
    assert bench.main(["--vs-mujoco", "--worlds", "1", "--steps", "1"]) == 2
    assert "pip install 'stairdog[bench]'" in capsys.readouterr().err


def _height_under(boxes, x, y):
    """Top of the highest (axis-aligned) terrain box over (x, y)."""
    return max(p[2] + h[2] for h, p, _ in boxes if abs(x - p[0]) <= h[0] and abs(y - p[1]) <= h[1])


@pytest.mark.parametrize("terrain", ["flat", "stairs"])
def test_mujoco_starts_where_ours_does(terrain):
    mujoco = pytest.importorskip("mujoco")
    sim = SimBatch(7, 1, terrain)
    model = bench.build_mujoco_model(sim)
    assert (model.nu, model.nv) == (12, 18)
    data = mujoco.MjData(model)
    feet = [
        g
        for g in range(model.ngeom)
        if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_SPHERE and model.geom_size[g, 0] == pytest.approx(0.022)
    ]
    assert len(feet) == 4
    boxes = sim.terrain_boxes()
    for i, state in enumerate(bench.mujoco_start_states(model, sim)):
        mujoco.mj_setState(model, data, state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
        mujoco.mj_kinematics(model, data)
        assert data.qpos[:3] == pytest.approx(sim.base_pos()[i], abs=1e-6)
        # Our start puts the lowest foot 5 mm above the terrain under it (on the stairs, with
        # the trunk pitched); MuJoCo's kinematics of the same state agree.
        gaps = [data.geom_xpos[g][2] - 0.022 - _height_under(boxes, *data.geom_xpos[g][:2]) for g in feet]
        assert min(gaps) == pytest.approx(0.005, abs=1e-4), (i, gaps)


def test_side_by_side_on_the_stairs_both_engines_keep_every_robot_up():
    pytest.importorskip("mujoco")
    report = bench.compare(worlds=4, threads=2, steps=10, warmup=5, terrain="stairs")
    engines = [r["engine"] for r in report["results"]]
    assert engines[0].startswith("stairdog") and engines[1].startswith("MuJoCo")
    for r in report["results"]:
        assert r["physics_steps_per_s"] > 0 and r["us_per_physics_step_per_thread"] > 0
        assert (r["worlds"], r["threads"], r["control_steps"]) == (4, 2, 10)
        assert (r["fallen"], r["non_finite"]) == (0, 0), r
    assert report["ratio_mujoco_over_ours"] > 0
    # Same robots, same starts, same targets: after 0.3 s the bases are still close together.
    assert report["median_final_base_gap_m"] < 0.03
    table = bench.format_table(report)
    assert "stairdog (Rapier)" in table and "MuJoCo" in table and "what differs" in table


@pytest.mark.parametrize("elliptic", [False, True])
def test_mujoco_friction_setting_decides_whether_it_stands_like_ours(elliptic):
    """Standing 2 s on flat ground: with Menagerie's friction (elliptic cones, impratio 100) MuJoCo's
    Go2 holds its hips and height as ours does; with MuJoCo's defaults its feet creep outwards."""
    pytest.importorskip("mujoco")
    sim = SimBatch(1, 1, "flat", "stand")
    model = bench.build_mujoco_model(sim, elliptic=elliptic)
    targets = bench.all_targets(sim, 100)
    _, qpos = bench.run_mujoco(model, sim, targets, 0, 1)
    ours, _ = bench.run_ours(sim, targets, 0)
    hips = [model.joint(n).qposadr[0] for n in sim.joint_names[::3]]
    splay = np.abs(qpos[0, hips]) - np.abs(sim.joint_pos()[0, ::3])
    height_gap = qpos[0, 2] - sim.base_pos()[0, 2]
    if elliptic:
        assert np.abs(splay).max() < 0.03 and abs(height_gap) < 0.005, (splay, height_gap)
    else:
        assert splay.min() > 0.1 and height_gap < -0.01, (splay, height_gap)
