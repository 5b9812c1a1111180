"""Rerun (rerun-sdk 0.46.1, the `viz` extra) reads our recordings: the robot's geometry from the
URDF, its transforms over time and the URDF text; the stairs it leaves raw (foxglove SceneUpdate,
which that version does not decode; pinned, so a Rerun that does shows up here). The shipped
blueprint loads."""

from __future__ import annotations

import subprocess

import pytest

pytest.importorskip("rerun")

from eval_support import recorded_run  # noqa: E402
from stairdog.analysis import rerun_view  # noqa: E402


def test_a_recording_converts_with_the_robot_and_its_motion(tmp_path_factory, tmp_path):
    mcap = sorted((recorded_run(tmp_path_factory) / "mcap").glob("*.mcap"))[0]
    rrd = rerun_view.convert(mcap, tmp_path / "rec.rrd")
    found = rerun_view.check(rrd)
    assert found["robot_geometry_entities"] >= 26  # every link's visual and collision shapes
    assert found["transform_rows"] > 100 and found["joint_state_rows"] > 10 and found["urdf_text"] == 1
    assert found["stair_boxes"] == 0, "Rerun now decodes SceneUpdate: update rerun_view's notes and the README"


def test_the_shipped_blueprint_is_a_valid_rerun_file(tmp_path):
    assert rerun_view.BLUEPRINT.is_file()
    proc = subprocess.run([rerun_view.rerun_exe(), "rrd", "verify", str(rerun_view.BLUEPRINT)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    out = rerun_view.write_blueprint(tmp_path / "b.rbl")
    assert out.stat().st_size > 1000


def test_a_missing_recording_is_a_clear_error(tmp_path):
    with pytest.raises(rerun_view.RerunError, match="no such recording"):
        rerun_view.convert(tmp_path / "none.mcap", tmp_path / "x.rrd")
