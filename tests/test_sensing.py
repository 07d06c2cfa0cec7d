"""Partial object models from simulated depth views (issue 7): rendering, back-projection, cropping."""

import numpy as np
import pytest

from pipeline.objects import load_object
from pipeline.plan import PlanConfig, object_pose
from pipeline.sensing import DepthCameraConfig, look_at, observe


def test_look_at_points_the_optical_axis_at_the_target():
    X = look_at(np.array([1.0, 2.0, 3.0]), np.array([0.0, 0.0, 0.0]))
    assert np.allclose(X[:3, :3].T @ X[:3, :3], np.eye(3))
    assert np.allclose(X[:3, 2], -np.array([1.0, 2.0, 3.0]) / np.sqrt(14))
    assert X[:3, 1] @ [0, 0, 1] < 0  # image down is world down


@pytest.fixture(scope="module")
def box_view():
    model = load_object("dumpling_box")  # 0.15 x 0.10 x 0.05 m, lying flat
    X_WO = object_pose(model, PlanConfig())
    p, n, info = observe(model, X_WO, np.random.default_rng(0))
    return model, X_WO, p, n, info


def test_two_view_cloud_lies_on_the_box_and_covers_the_faces_the_cameras_see(box_view):
    model, X_WO, p, n, info = box_view
    mesh = model.mesh.copy()
    mesh.apply_transform(X_WO)
    lo, hi = mesh.bounds  # the box rests axis-aligned, so its mesh is its bounding box
    assert np.allclose(np.sort(hi - lo), [0.05, 0.10, 0.15], atol=1e-6)
    # Distance to the box's surface: outside, to the box; inside, to the nearest face.
    outside = np.linalg.norm(np.maximum(np.maximum(lo - p, p - hi), 0.0), axis=1)
    inside = np.minimum(p - lo, hi - p).min(axis=1)
    d = np.where(outside > 0, outside, np.abs(inside))
    # The stated noise at about 0.6 m is 1.2-1.3 mm (sigma): within 3 mm of the surface, all of it.
    assert np.median(d) < 0.001 and d.max() < 0.004
    assert len(info["points_per_view"]) == 2 and min(info["points_per_view"]) > 1000

    # The cameras stand at -x, one at -y and one at +y, above: they see the top, the -x face and both
    # y faces, not the +x face behind the box (nor the bottom on the table).
    def on(axis, value):
        """Points on the face at p[axis] = value, away from its edges."""
        others = [k for k in range(3) if k != axis]
        inside = np.all((p[:, others] > lo[others] + 0.005) & (p[:, others] < hi[others] - 0.005), axis=1)
        return (np.abs(p[:, axis] - value) < 0.003) & inside

    for axis, value, name in ((2, hi[2], "top"), (0, lo[0], "-x"), (1, lo[1], "-y"), (1, hi[1], "+y")):
        assert on(axis, value).sum() > 300, name
    assert on(0, hi[0]).sum() == 0
    assert p[:, 2].min() > 0.005  # the table is gone
    # Normals face the cameras: on the top face, up.
    assert np.mean(n[on(2, hi[2]), 2] > 0.9) > 0.9


def test_too_few_points_is_a_clear_error():
    from pipeline.errors import UserError

    model = load_object("dumpling_box")
    X_WO = object_pose(model, PlanConfig())
    far = DepthCameraConfig(views=[[0.0, 0.0, 1.9]], max_depth=0.5)  # everything beyond the depth range
    with pytest.raises(UserError, match="see only"):
        observe(model, X_WO, np.random.default_rng(0), far)


def test_transfer_on_two_depth_views_lifts_the_object():
    """Planned and refined on what two depth cameras see of a tea cup (never its mesh): lifted by physics."""
    from pipeline.demonstration import load_demonstration
    from pipeline.evaluate import run_trial
    from pipeline.learn import learn
    from pipeline.scenario import load_scenario

    scenario = load_scenario()
    demo = load_demonstration("rim-water_glass")
    t = run_trial(scenario, learn(demo, scenario), demo, "tea_cup_1", seed=0, partial=True)
    assert t.success and t.lift_m >= 0.20, (t.failure_mode, t.rejections)


SMALL = "{planning: {optimise: {candidates: 40, initial_samples: 400, steps: 20}, query: {n_kernels: 1000}}}"


def _plan_cli(tmp_path, cloud):
    import subprocess
    import sys

    out = tmp_path / "plan.json"
    r = subprocess.run(
        [sys.executable, "-m", "pipeline.cli", "plan", "--demo", "rim-water_glass", "--cloud", str(cloud),
         "--scenario-text", SMALL, "--out", str(out), "--quiet"],
        capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    return r, out


@pytest.mark.parametrize(
    ("make", "needle"),
    [
        (lambda p: p[:50], "at least 100 needed"),
        (lambda p: np.where(np.arange(len(p))[:, None] == 7, np.nan, p), "NaN"),
        (lambda p: 1000.0 * p, "millimetres"),
        (lambda p: p[:, :2], "(m, 3) or (m, 6)"),
    ],
)
def test_bad_cloud_files_are_one_line_errors(tmp_path, box_view, make, needle):
    _, _, p, _, _ = box_view
    path = tmp_path / "cloud.npy"
    np.save(path, make(p))
    r, out = _plan_cli(tmp_path, path)
    assert r.returncode == 2 and needle in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert not out.exists()
    r, out = _plan_cli(tmp_path, tmp_path / "missing.ply")
    assert r.returncode == 2 and "not found" in r.stderr and not out.exists()


def test_a_users_cloud_file_is_planned_on(tmp_path, box_view):
    """The same path a real sensor's data takes: a .ply (points only, normals estimated) to plan.json."""
    import json

    import open3d as o3d

    _, _, p, _, _ = box_view
    path = tmp_path / "scan.ply"
    pc = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(p))
    o3d.io.write_point_cloud(str(path), pc)
    r, out = _plan_cli(tmp_path, path)
    assert r.returncode == 0, r.stderr
    doc = json.loads(out.read_text())
    assert doc["clusters"] and doc["object"] == str(path)
