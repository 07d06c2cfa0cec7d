"""Objects: bundled stand-ins, Drake's YCB objects and user meshes, graspable in Drake."""

import json
import os
import subprocess
import sys
import time

import numpy as np
import pytest
import trimesh

from pipeline.errors import UserError
from pipeline.objects import (
    Decomposition,
    bundled_ids,
    load_object,
    object_cloud,
    parts_signed_distance,
    ycb_urls,
)
from pipeline.objects.resting import settle_object
from pipeline.scenario import load_scenario

PAPER_IDS = (
    "mug_1 mug_2 mug_3 water_glass tea_cup_1 tea_cup_2 coke_bottle tablet_tube toothpaste_tube dumpling_box "
    "chocsticks_box drops_box herring_tin spray_tin moisturiser antiperspirant stapler wooden_bowl cutlery_holder"
).split()

# A cloud point lies on the collision surface when the union of convex parts is this close to it:
# shapes of revolution have exact sector parts (0.2 mm); CoACD (boxes, the stapler, user meshes)
# leaves parts up to a few millimetres off a curved surface.
SURFACE_TOL_P99 = 0.002
SURFACE_TOL_MAX = 0.003


def mesh_tolerance(model) -> float:
    """General meshes (YCB scans, user files) go through CoACD, whose concavity threshold is a
    fraction of the bounding-box diagonal: parts may stand that far off the surface."""
    return Decomposition().threshold * float(np.linalg.norm(model.mesh.extents))


# After one second resting on the table, the object is this close to its computed stable pose.
SETTLE_TOL_M = 0.004
SETTLE_TOL_DEG = 3.0

needs_ycb = pytest.mark.skipif(
    not __import__("os").environ.get("DRAKE_MODELS_DIR"), reason="DRAKE_MODELS_DIR is not set (no local drake_models)"
)


def test_catalogue_has_every_object_the_paper_names():
    assert bundled_ids() == PAPER_IDS


@pytest.mark.parametrize("obj", PAPER_IDS)
def test_bundled_object_cloud_lies_on_its_collision_surface(obj, rng):
    model = load_object(obj)
    assert 0.02 <= model.mass <= 0.5
    assert model.extents.max() <= 0.25
    X_WO = model.rest_poses[0]
    p, n = object_cloud(model, X_WO, rng)
    assert len(p) > 1000
    d = parts_signed_distance(model.parts, p, X_WO)
    assert np.percentile(np.abs(d), 99) < SURFACE_TOL_P99
    assert np.abs(d).max() < SURFACE_TOL_MAX
    # The face resting on the table is not part of the cloud.
    assert not np.any((p[:, 2] < 1e-3) & (n[:, 2] < -0.9))
    assert np.allclose(np.linalg.norm(n, axis=1), 1.0)


def test_mug_cloud_reaches_inside_and_through_the_handle(rng):
    model = load_object("mug_1")
    X_WO = model.rest_poses[0]
    p, n = object_cloud(model, X_WO, rng)
    r = np.linalg.norm(p[:, :2], axis=1)
    # Inside the cup: on the inner wall (inward normals) and on the inner bottom.
    inner_wall = (r < 0.038) & (p[:, 2] > 0.02) & (np.einsum("ij,ij->i", n[:, :2], p[:, :2]) < 0)
    inner_bottom = (r < 0.03) & (p[:, 2] < 0.01) & (n[:, 2] > 0.9)
    assert inner_wall.sum() > 500 and inner_bottom.sum() > 100
    # The handle hole: points on the handle's inner face, the one facing the body.
    handle = (p[:, 0] > 0.045) & (np.abs(p[:, 1]) < 0.01) & (n[:, 0] < -0.7)
    assert handle.sum() > 20
    # The collision geometry leaves the cavity and the hole empty.
    cavity = np.array([[0.0, 0.0, 0.05], [0.0, 0.0, 0.09], [0.02, 0.0, 0.03]])
    hole = np.array([[0.057, 0.0, 0.052]])
    assert np.all(parts_signed_distance(model.parts, cavity, X_WO) > 0.015)
    assert np.all(parts_signed_distance(model.parts, hole, X_WO) > 0.004)


def _settles(model, pose_index=0):
    X = model.rest_poses[pose_index].copy()
    X[:3, 3] += [0.1, 0.0, 0.0005]
    Y = settle_object(load_scenario().simulation, model, X, duration=1.0)
    moved = np.linalg.norm(Y[:3, 3] - X[:3, 3])
    angle = np.degrees(np.arccos(np.clip((np.trace(X[:3, :3].T @ Y[:3, :3]) - 1) / 2, -1, 1)))
    return moved, angle


@pytest.mark.slow
@pytest.mark.parametrize("obj", PAPER_IDS)
def test_bundled_object_rests_in_its_stable_pose(obj):
    moved, angle = _settles(load_object(obj))
    assert moved < SETTLE_TOL_M and angle < SETTLE_TOL_DEG, (moved, angle)


@needs_ycb
@pytest.mark.slow
@pytest.mark.parametrize("url", ycb_urls())
def test_ycb_object_is_decomposed_from_its_visual_mesh_and_rests(url, rng):
    model = load_object(url)
    # Drake's SDF collides the mustard bottle and the potted meat can as boxes; here the parts
    # come from the visual mesh, so the cloud (from the same mesh) lies on them.
    X_WO = model.rest_poses[0]
    p, _ = object_cloud(model, X_WO, rng)
    d = parts_signed_distance(model.parts, p, X_WO)
    tol = mesh_tolerance(model)
    assert np.percentile(np.abs(d), 99) < tol and np.abs(d).max() < 1.5 * tol
    moved, angle = _settles(model)
    assert moved < SETTLE_TOL_M and angle < SETTLE_TOL_DEG, (moved, angle)


# --- user meshes -----------------------------------------------------------------------------------


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("GRASP_TRANSFER_CACHE", str(tmp_path / "cache"))
    return tmp_path / "cache"


def _random_rotation(rng):
    from scipy.spatial.transform import Rotation

    X = np.eye(4)
    X[:3, :3] = Rotation.random(random_state=rng).as_matrix()
    return X


@pytest.mark.slow
def test_split_scan_with_holes_in_any_orientation_becomes_a_resting_object(tmp_path, cache, rng):
    """A textured scan: faces split at seams (no shared vertices), a hole, a random orientation."""
    mesh = trimesh.creation.cylinder(radius=0.03, height=0.08, sections=32)
    mesh.apply_transform(_random_rotation(rng))
    mesh.apply_translation([0.3, -0.2, 0.5])
    mesh.unmerge_vertices()
    keep = np.ones(len(mesh.faces), bool)
    keep[rng.choice(len(mesh.faces), 6, replace=False)] = False  # holes
    mesh.update_faces(keep)
    path = tmp_path / "scan.obj"
    mesh.export(path)
    model = load_object(str(path))
    assert model.mesh.is_watertight
    X_WO = model.rest_poses[0]
    p, _ = object_cloud(model, X_WO, rng)
    d = parts_signed_distance(model.parts, p, X_WO)
    assert np.percentile(np.abs(d), 99) < mesh_tolerance(model)
    moved, angle = _settles(model)
    assert moved < SETTLE_TOL_M and angle < SETTLE_TOL_DEG
    # The decomposition is cached by content: a second load does not decompose again.
    assert len(list(cache.iterdir())) == 1
    again = load_object(str(path))
    assert again.sdf_path == model.sdf_path


@pytest.mark.slow
def test_file_of_overlapping_convex_parts_is_unioned(tmp_path, cache, rng):
    """Two overlapping boxes in one file: the interior faces go before sampling."""
    a = trimesh.creation.box([0.1, 0.04, 0.04])
    b = trimesh.creation.box([0.04, 0.1, 0.04])
    path = tmp_path / "cross.stl"
    trimesh.util.concatenate([a, b]).export(path)
    model = load_object(str(path))
    X_WO = model.rest_poses[0]
    p, _ = object_cloud(model, X_WO, rng)
    p_O = (p - X_WO[:3, 3]) @ X_WO[:3, :3]
    inside_a = np.all(np.abs(p_O) < [0.05 - 1e-3, 0.02 - 1e-3, 0.02 - 1e-3], axis=1)
    inside_b = np.all(np.abs(p_O) < [0.02 - 1e-3, 0.05 - 1e-3, 0.02 - 1e-3], axis=1)
    assert not np.any(inside_a | inside_b)
    assert model.mesh.volume == pytest.approx(0.1 * 0.04 * 0.04 * 2 - 0.04**3, rel=0.02)


def test_millimetre_mesh_suggests_a_scale(tmp_path, cache):
    path = tmp_path / "mm.stl"
    trimesh.creation.box([80.0, 80.0, 95.0]).export(path)
    with pytest.raises(UserError, match="--scale 0.001"):
        load_object(str(path))


@pytest.mark.parametrize(
    "name, content, needle",
    [
        ("missing.obj", None, "not a bundled id"),
        ("empty.obj", "", "empty mesh"),
        ("notes.txt", "hello", "not a mesh file"),
        ("garbage.stl", "solid x\n  facet normal nan\nendsolid\n", "empty mesh"),
    ],
)
def test_bad_files_are_one_line_errors(tmp_path, cache, name, content, needle):
    path = tmp_path / name
    if content is not None:
        path.write_text(content)
    with pytest.raises(UserError, match=needle):
        load_object(str(path))


def test_cli_objects_lists_bundled_and_ycb():
    r = subprocess.run([sys.executable, "-m", "pipeline.cli", "objects", "--json", "-"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    rows = json.loads(r.stdout)
    ids = [row["id"] for row in rows]
    assert ids[: len(PAPER_IDS)] == PAPER_IDS
    assert sum(row["kind"] == "ycb" for row in rows) == len(ycb_urls())
    mug = rows[0]
    assert 0.09 <= mug["extents_m"][2] <= 0.10 and 0.2 <= mug["mass_kg"] <= 0.4


def test_cli_object_errors_are_one_line_exit_2(tmp_path, cache):
    mm = tmp_path / "mug_in_mm.stl"
    trimesh.creation.cylinder(radius=40.0, height=95.0).export(mm)
    env = dict(os.environ, GRASP_TRANSFER_CACHE=str(cache))
    for args, needle in (([str(mm)], "--scale 0.001"), ([str(tmp_path / "nope.obj")], "not a bundled id")):
        r = subprocess.run(
            [sys.executable, "-m", "pipeline.cli", "object", *args], capture_output=True, text=True, env=env
        )
        assert r.returncode == 2 and needle in r.stderr, r.stderr
        assert len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.stderr
    assert not cache.exists() or not any(cache.iterdir())  # nothing half-made in the cache
    # The same file with its scale given is a fine object.
    r = subprocess.run(
        [sys.executable, "-m", "pipeline.cli", "object", str(mm), "--scale", "0.001", "--json", "-"],
        capture_output=True,
        text=True,
        env=env,
    )
    assert r.returncode == 0, r.stderr
    info = json.loads(r.stdout)
    assert info["extents_m"] == pytest.approx([0.08, 0.08, 0.095], abs=2e-3) and info["rest_poses"] >= 1


def test_two_processes_preparing_one_mesh_make_one_cache_entry(tmp_path, cache):
    """Parallel processes (tests, Ray workers) asking for the same user mesh at once: one prepares
    it, the other waits for it and reads the finished entry; both load the same object."""
    box = tmp_path / "box.stl"
    trimesh.creation.box([0.07, 0.05, 0.04]).export(box)
    env = dict(os.environ, GRASP_TRANSFER_CACHE=str(cache))
    cmd = [sys.executable, "-m", "pipeline.cli", "object", str(box), "--json", "-"]
    procs = [subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env) for _ in "ab"]
    out = [p.communicate(timeout=600) for p in procs]
    assert all(p.returncode == 0 for p in procs), [e for _, e in out]
    # Exactly one of them decomposed the mesh; both report the same object.
    assert sum("convex decomposition" in e for _, e in out) == 1, [e for _, e in out]
    a, b = (json.loads(o) for o, _ in out)
    a.pop("prepared_s"), b.pop("prepared_s")  # each command's own time
    assert a == b
    assert len([p for p in (cache / "objects").iterdir() if p.is_dir()]) == 1


def test_the_convex_decomposition_runs_apart_and_a_failure_is_one_line():
    """CoACD runs in a child process: its parts come back from there, and a run past the time limit
    (as a native crash would) gives a one-line UserError after one retry with coarser settings,
    while this process goes on."""
    import trimesh

    from pipeline.objects import decompose

    box = trimesh.creation.box([0.06, 0.04, 0.02])
    parts, _ = decompose(box)
    assert parts and sum(p.volume for p in parts) == pytest.approx(box.volume, rel=0.05)
    with pytest.raises(UserError) as e:
        decompose(box, timeout_s=0.0)
    assert "timed out" in str(e.value) and "coarser settings" in str(e.value) and "\n" not in str(e.value)


_SLOW_DECOMPOSITION = """
import trimesh
from pipeline.objects import Decomposition, decompose

if __name__ == "__main__":
    torus = trimesh.creation.torus(0.05, 0.02, major_sections=64, minor_sections=32)
    fine = Decomposition(threshold=0.005, max_parts=-1, preprocess_resolution=100, mcts_iterations=400, mcts_nodes=40)
    print("decomposing", flush=True)
    decompose(torus, fine, timeout_s=120)
"""


@pytest.mark.slow
def test_a_killed_process_takes_its_decomposition_with_it(tmp_path):
    """kill -9 of a process that is decomposing (a Ray worker killed midway) ends its CoACD child
    too: that child ran on at a full core, past any time limit, when nothing ended it."""
    import psutil

    script = tmp_path / "decompose.py"
    script.write_text(_SLOW_DECOMPOSITION)
    parent = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True)
    children = []
    try:
        assert parent.stdout.readline().strip() == "decomposing"

        def busy_child():  # the decomposing child, once it has spent seconds inside CoACD
            for c in psutil.Process(parent.pid).children(recursive=True):
                try:
                    if "spawn_main" in " ".join(c.cmdline()) and c.cpu_times().user > 4.0:
                        return c
                except psutil.Error:
                    pass
            return None

        t0 = time.time()
        while not busy_child() and time.time() - t0 < 60:
            time.sleep(0.2)
        assert busy_child(), "no decomposition ran"
        children = psutil.Process(parent.pid).children(recursive=True)
        parent.kill()
        parent.wait(timeout=10)
        _, alive = psutil.wait_procs(children, timeout=10)
        assert not alive, [c.cmdline() for c in alive]
    finally:
        if parent.poll() is None:
            parent.kill()
        for c in children:
            if c.is_running():
                c.kill()


def test_a_scan_with_holes_becomes_a_solid_and_a_cup_stays_open():
    """The remeshing seals small holes before it fills the inside: a sphere with 5% of its faces
    missing is the solid sphere (it came out a hollow shell of 9% of the volume), while an open cup
    with a few faces missing keeps its cavity."""
    from pipeline.objects import make_watertight

    rng = np.random.default_rng(0)
    sphere = trimesh.creation.icosphere(subdivisions=4, radius=0.04)
    sphere.update_faces(rng.random(len(sphere.faces)) > 0.05)
    sphere.remove_unreferenced_vertices()
    solid = make_watertight(sphere)
    assert solid.is_watertight and solid.volume == pytest.approx(4 / 3 * np.pi * 0.04**3, rel=0.1)

    outer = trimesh.creation.cylinder(radius=0.04, height=0.09)
    inner = trimesh.creation.cylinder(radius=0.036, height=0.09)
    inner.apply_translation([0, 0, 0.006])
    cup = outer.difference(inner)
    cup.update_faces(rng.random(len(cup.faces)) > 0.02)
    cup.remove_unreferenced_vertices()
    walls = make_watertight(cup)
    assert walls.is_watertight and walls.volume < 0.4 * outer.volume


def test_the_resting_pose_check_runs_with_the_simulation_it_is_given_and_the_cache_keys_on_it(
    tmp_path, cache, monkeypatch
):
    """A user's physics reaches the resting poses' check (not the default scenario's), and a
    different setting is a different cache entry, never the other's result."""
    import json

    from pipeline.objects import loading
    from pipeline.scene import SimulationConfig

    seen = []
    check = loading.verify_rest_poses

    def spy(model, candidates, simulation, **kw):  # the real check, its settings noted
        seen.append(simulation)
        return check(model, candidates, simulation, **kw)

    monkeypatch.setattr(loading, "verify_rest_poses", spy)

    path = tmp_path / "block.stl"
    trimesh.creation.box([0.06, 0.04, 0.03]).export(path)
    default = load_object(str(path))
    slippery = SimulationConfig(table_friction=0.2, object_friction=0.3)
    other = load_object(str(path), simulation=slippery)
    assert default.sdf_path.parent != other.sdf_path.parent
    assert [s.table_friction for s in seen] == [SimulationConfig().table_friction, 0.2]
    assert load_object(str(path)).sdf_path == default.sdf_path  # the default's entry is reused
    assert len(seen) == 2
    for model in (default, other):
        report = json.loads((model.sdf_path.parent / "meta.json").read_text())["rest_check"]
        assert report and all(r["stable"] for r in report[: len(model.rest_poses)])
