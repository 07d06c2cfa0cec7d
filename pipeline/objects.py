"""Objects to grasp: the bundled stand-ins, Drake's YCB objects and any user mesh, all made graspable.

Every object becomes an ObjectModel: a watertight surface mesh in the object frame O (what the
planner's clouds are sampled from), a convex decomposition of it (CoACD; what the physics collides
with, so a mug's inside or a handle's hole stays open), an SDF with mass and inertia, and its
stable resting poses on the table. The bundled objects are built in code from
models/objects/catalog.yaml and committed (``python -m pipeline.objects`` regenerates them); YCB
objects and user meshes are decomposed on first use and cached by content.

An object is named by a bundled id (``mug_1``), a package:// URL (of an SDF or a mesh), or a mesh
file (.obj, .stl, .ply, .gltf, .glb; metres unless scaled).
"""

import dataclasses
import hashlib
import json
import math
import os
import shutil
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
from pydrake.common.yaml import yaml_load_typed

from pipeline.errors import UserError
from pipeline.files import atomic_folder, write_text_atomically
from pipeline.paths import models_dir, resolve_url

MESH_SUFFIXES = (".obj", ".stl", ".ply", ".gltf", ".glb", ".off")
MAX_EXTENT_M = 2.0
# The least thickness (m) of an object across its thinnest principal axis: a flat sheet or a line of
# faces has no volume for physics to hold.
MIN_THICKNESS_M = 0.001
# Bump when the processing or decomposition changes, so that cached results are rebuilt.
PIPELINE_VERSION = 2
# Holes (in voxels of the remeshing grid, extent / 80) that the remeshing seals before it fills the
# inside: a scan with a few faces missing is a solid, not a shell (measured: a 4 cm sphere with 5% of
# its faces removed came out at 9% of its volume). A mug's opening or a handle's hole is far wider.
SEAL_VOXELS = 3


@dataclasses.dataclass
class ObjectSpec:
    # Short id on the command line.
    id: str = ""
    # Human-readable name.
    name: str = ""
    # Shape builder (a key of SHAPES).
    shape: str = ""
    # The builder's parameters, metres.
    dims: dict[str, float] = dataclasses.field(default_factory=dict)
    # Density for mass and inertia, kg/m^3.
    density: float = 1000.0
    # "upright" (rests on the face it was built on) or "stable" (most probable stable pose).
    rest: str = "upright"


@dataclasses.dataclass
class Catalog:
    # The bundled objects.
    objects: list[ObjectSpec] = dataclasses.field(default_factory=list)


@dataclasses.dataclass
class Decomposition:
    """Settings of the convex decomposition (CoACD)."""

    # Concavity threshold (CoACD's `threshold`): lower gives more, tighter parts.
    threshold: float = 0.04
    # Upper bound on the number of convex parts (-1: none).
    max_parts: int = 24
    # CoACD's preprocessing voxel resolution.
    preprocess_resolution: int = 50
    # Monte Carlo tree search effort.
    mcts_iterations: int = 100
    mcts_nodes: int = 20
    mcts_max_depth: int = 3
    # Seed of CoACD's randomness.
    seed: int = 0


@dataclasses.dataclass
class UserMeshConfig:
    """How a user's mesh file becomes an object (bundled and YCB objects bring their own size and
    mass): the scenario's `user_mesh`, and --scale, --mass, --density on the command line."""

    # Factor from the file's units to metres (a file in millimetres: 0.001).
    scale: float = 1.0
    # Mass (kg); 0: the watertight volume times `density`.
    mass_kg: float = 0.0
    # Density (kg/m^3) that gives the mass when mass_kg is 0 (household plastic, card and glass
    # containers with air inside: a few hundred).
    density: float = 500.0

    def options(self) -> dict:
        """load_object's keyword arguments."""
        return {"scale": self.scale, "density": self.density, "mass": self.mass_kg}


@dataclasses.dataclass
class ObjectModel:
    """A graspable object: its surface, its collision parts, its physics model and resting poses.

    mesh: watertight trimesh in the object frame O; parts: convex trimeshes in O; sdf_path: the
    physics model (one body whose frame is O); rest_poses: (k, 4, 4) X_WO that rest it on the
    table top (z = 0), most probable first.
    """

    id: str
    name: str
    source: str
    mesh: object
    parts: list
    sdf_path: Path
    mass: float
    rest_poses: np.ndarray
    decomposition_s: float = 0.0

    @property
    def extents(self) -> np.ndarray:
        """(3,) size of the axis-aligned box of the object at its first resting pose, metres."""
        m = self.mesh.copy()
        m.apply_transform(self.rest_poses[0])
        return m.extents


# ----------------------------------------------------------------------------------------------
# Shapes, built in the object frame with z up and the resting face at z = 0.


def _revolve(profile, sections: int = 64):
    """Returns the watertight solid of revolution about z of a closed (r, z) profile that starts
    and ends on the axis."""
    import trimesh

    mesh = trimesh.creation.revolve(np.asarray(profile, float), sections=sections)
    mesh.merge_vertices()
    mesh.fix_normals()
    return mesh


def _revolved_parts(quads, sections: int = 36) -> list:
    """Returns convex parts of a solid of revolution: each convex (r, z) polygon of `quads`, swept
    over `sections` equal sectors, as the hull of its corners at the sector's two bounding angles.

    Each part's faces are chords of the true surface, off it by r (1 - cos(pi / sections)) at most
    (0.15 mm at r = 4 cm with 36 sectors), far closer than a general decomposition gets on a thin
    curved shell.
    """
    import trimesh

    parts = []
    angles = np.linspace(0, 2 * np.pi, sections + 1)
    for quad in quads:
        q = np.asarray(quad, float)
        for a0, a1 in zip(angles[:-1], angles[1:], strict=True):
            pts = [(r * math.cos(a), r * math.sin(a), z) for a in (a0, a1) for r, z in q]
            parts.append(trimesh.Trimesh(np.array(pts)).convex_hull)
    return parts


def _tube_parts(path: np.ndarray, radius: float) -> list:
    """Returns convex parts of a tube swept along the polyline `path` (n, 3): the hulls of rings at
    consecutive points, so the parts follow the same polyline as the swept mesh."""
    import trimesh

    rings, tangents = [], []
    for k in range(len(path)):
        t = path[min(k + 1, len(path) - 1)] - path[max(k - 1, 0)]
        t /= np.linalg.norm(t)
        u = np.cross(t, [0.0, 1.0, 0.0] if abs(t[1]) < 0.9 else [1.0, 0.0, 0.0])
        u /= np.linalg.norm(u)
        v = np.cross(t, u)
        a = np.linspace(0, 2 * np.pi, 16, endpoint=False)
        rings.append(path[k] + radius * (np.cos(a)[:, None] * u + np.sin(a)[:, None] * v))
        tangents.append(t)
    # Neighbouring pieces overlap by `lap` along the path, so that their union is one solid
    # (pieces that only touch at a shared ring would leave a seam of non-manifold edges).
    lap = 0.05 * radius
    parts = []
    for k in range(len(path) - 1):
        r0 = rings[k] - (lap * tangents[k] if k > 0 else 0.0)
        r1 = rings[k + 1] + (lap * tangents[k + 1] if k + 1 < len(path) - 1 else 0.0)
        parts.append(trimesh.Trimesh(np.concatenate([r0, r1])).convex_hull)
    return parts


def _union(meshes):
    import trimesh

    return trimesh.boolean.union(meshes, engine="manifold")


def _handle(d, x_wall: float, wall: float, z_mid: float, kind: int):
    """Returns (mesh, parts) of a handle swept along a C-shaped path in the x-z plane, its ends in
    the middle of the wall whose outer face is at x_wall (so nothing pokes into the cup).

    kind 1: a round loop (a half ellipse); kind 2: a squarer loop with straight top and bottom.
    """
    span, reach, t = d["handle_span"], d["handle_reach"], d["handle_thickness"]
    x0 = x_wall - 0.5 * wall
    if kind == 1:
        a = np.linspace(-np.pi / 2, np.pi / 2, 17)
        path = np.stack([x0 + (reach + 0.5 * t) * np.cos(a), np.zeros_like(a), z_mid + 0.5 * span * np.sin(a)], 1)
    else:
        r = 0.35 * min(span, reach)
        pts = []
        for cx, cz, a0 in (
            (x0 + reach - r, z_mid - span / 2 + r, -np.pi / 2),
            (x0 + reach - r, z_mid + span / 2 - r, 0.0),
        ):
            a = np.linspace(a0, a0 + np.pi / 2, 6)
            pts.append(np.stack([cx + r * np.cos(a), np.zeros_like(a), cz + r * np.sin(a)], 1))
        bottom = np.array([[x0, 0.0, z_mid - span / 2]])
        top = np.array([[x0, 0.0, z_mid + span / 2]])
        path = np.concatenate([bottom, pts[0], pts[1], top])
    # The handle's surface is the union of its convex parts, so the two agree by construction.
    parts = _tube_parts(path, 0.5 * t)
    return _union(parts), parts


def _cup(d):
    """Mugs, glasses, tea cups: a shell of revolution (open top, solid base), optionally a handle."""
    rb, rt, h, w, base = d["r_bottom"], d["r_top"], d["height"], d["wall"], d["base"]
    # Inner wall follows the outer one, `w` inwards.
    rob = rb + (rt - rb) * base / h
    rib = rob - w
    profile = [(0, 0), (rb, 0), (rt, h), (rt - w, h), (rib, base), (0, base)]
    body = _revolve(profile)
    # Convex parts: the base (a frustum) and the wall, sector by sector.
    parts = [_revolve([(0, 0), (rb, 0), (rob, base), (0, base)]).convex_hull]
    parts += _revolved_parts([[(rob, base), (rt, h), (rt - w, h), (rib, base)]])
    kind = int(d.get("handle", 0))
    if not kind:
        return body, parts
    z_mid = 0.5 * h + 0.03 * h
    r_at = rb + (rt - rb) * z_mid / h
    handle, handle_parts = _handle(d, r_at, w, z_mid, kind)
    return _union([body, handle]), parts + handle_parts


def _bottle(d):
    """Bottles and spray tins: a solid of revolution with a shoulder, a neck and a cap."""
    r, h, s, rn, ch = d["radius"], d["height"], d["shoulder"], d["neck_radius"], d["cap_height"]
    e = 0.004  # rounded bottom edge
    profile = [(0, 0), (r - e, 0), (r, e), (r, s)]
    for a in np.linspace(0, np.pi / 2, 8)[1:]:  # shoulder, a quarter ellipse to the neck
        profile.append((rn + (r - rn) * math.cos(a), s + (h - ch - s) * math.sin(a)))
    profile += [(rn + 0.001, h - ch), (rn + 0.001, h), (0, h)]
    return _revolve(profile)


def _cylinder(d):
    """Tubes, moisturiser and anti-perspirant: a cylinder with a cap of its own radius on top."""
    r, h, rc, hc = d["radius"], d["height"], d["cap_radius"], d["cap_height"]
    e = 0.002
    profile = [(0, 0), (r - e, 0), (r, e), (r, h - hc), (rc, h - hc), (rc, h - e), (rc - e, h), (0, h)]
    return _revolve(profile, sections=48)


def _box(d):
    import trimesh

    m = trimesh.creation.box([d["x"], d["y"], d["z"]])
    m.apply_translation([0, 0, d["z"] / 2])
    return m


def _stadium(d):
    """A tin with rounded ends: the hull of two cylinders."""
    import trimesh

    L, W, H = d["length"], d["width"], d["height"]
    ends = []
    for x in (-(L - W) / 2, (L - W) / 2):
        c = trimesh.creation.cylinder(radius=W / 2, height=H, sections=48)
        c.apply_translation([x, 0, H / 2])
        ends.append(c)
    return trimesh.util.concatenate(ends).convex_hull


def _tube(d):
    """A toothpaste tube: an elliptical end tapering to a flat seal, with a cap; built lying flat."""
    import trimesh

    L, W, T, seal = d["length"], d["width"], d["thickness"], d["seal"]
    a = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    ellipse = np.stack([np.zeros_like(a), 0.5 * W * np.cos(a), 0.5 * T * np.sin(a)], 1)
    flat = np.array([[L, y, z] for y in (-W / 2 * 1.05, W / 2 * 1.05) for z in (-seal / 2, seal / 2)])
    body = trimesh.Trimesh(np.concatenate([ellipse, flat])).convex_hull
    cap = trimesh.creation.cylinder(radius=d["cap_radius"], height=d["cap_length"], sections=32)
    cap.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [0, 1, 0]))
    cap.apply_translation([-d["cap_length"] / 2 + 0.002, 0, 0])
    m = _union([body, cap])
    m.apply_translation([0, 0, -m.bounds[0, 2]])
    return m


def _stapler(d):
    """A stapler: a base plate, a hinge block and an arm rising slightly from the hinge."""
    import trimesh

    L, W, H = d["length"], d["width"], d["height"]
    base = trimesh.creation.box([L, W, 0.3 * H])
    base.apply_translation([0, 0, 0.15 * H])
    hinge = trimesh.creation.box([0.2 * L, 0.8 * W, 0.8 * H])
    hinge.apply_translation([-0.4 * L, 0, 0.4 * H])
    arm = trimesh.creation.box([0.95 * L, 0.75 * W, 0.35 * H])
    tilt = trimesh.transformations.rotation_matrix(-0.06, [0, 1, 0])
    arm.apply_transform(tilt)
    arm.apply_translation([0.0, 0, 0.72 * H])
    m = _union([base, hinge, arm])
    m.apply_translation([0, 0, -m.bounds[0, 2]])
    return m


def _bowl(d):
    """A bowl: a spherical-cap shell on a flat foot."""
    R, H, w, rb = d["radius"], d["height"], d["wall"], d["base_radius"]
    outer = []
    for a in np.linspace(0, np.pi / 2, 16):
        outer.append((rb + (R - rb) * math.sin(a), H * (1 - math.cos(a))))
    inner = [(max(r - w, 0.0), max(z, w)) for r, z in reversed(outer)]
    profile = [(0, 0), *outer, (outer[-1][0] - w, H), *inner[1:], (0, w)]
    mesh = _revolve(profile)
    # Convex parts: the foot, then the wall in a few bands of the profile, sector by sector.
    parts = [_revolve([(0, 0), (rb, 0), (rb - w, w), (0, w)]).convex_hull]
    inner_fwd = inner[::-1]
    bands = [0, 3, 6, 9, 12, 15]
    quads = [[outer[i], outer[j], inner_fwd[j], inner_fwd[i]] for i, j in zip(bands[:-1], bands[1:], strict=True)]
    parts += _revolved_parts(quads, sections=32)
    return mesh, parts


def _open_box(d):
    """An open-topped box (a cutlery holder)."""
    import trimesh

    x, y, z, w = d["x"], d["y"], d["z"], d["wall"]
    outer = trimesh.creation.box([x, y, z])
    outer.apply_translation([0, 0, z / 2])
    inner = trimesh.creation.box([x - 2 * w, y - 2 * w, z])
    inner.apply_translation([0, 0, z / 2 + w])
    return trimesh.boolean.difference([outer, inner], engine="manifold")


SHAPES = {
    "cup": _cup,
    "bottle": _bottle,
    "cylinder": _cylinder,
    "box": _box,
    "stadium": _stadium,
    "tube": _tube,
    "stapler": _stapler,
    "bowl": _bowl,
    "open_box": _open_box,
}


# ----------------------------------------------------------------------------------------------
# Mesh processing, decomposition, SDF


def _load_mesh_file(path: Path, scale: float = 1.0):
    """Returns the mesh of a file in metres (scaled), glTF's y-up turned to Drake's z-up; UserError on bad input."""
    import trimesh

    if not path.is_file():
        raise UserError(f"file not found: {path}")
    if path.suffix.lower() not in MESH_SUFFIXES:
        raise UserError(f"{path}: not a mesh file (expected one of {', '.join(MESH_SUFFIXES)})")
    try:
        loaded = trimesh.load(str(path), force="mesh", process=False)
    except Exception as e:
        raise UserError(
            f"{path}: cannot read the mesh ({type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''})"
        ) from None
    if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0:
        raise UserError(f"{path}: empty mesh (no triangles)")
    mesh = loaded
    if path.suffix.lower() in (".gltf", ".glb"):
        # glTF is y-up; Drake turns it z-up by +90 deg about x, so do the same here.
        mesh.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0]))
    if scale != 1.0:
        mesh.apply_scale(scale)
    if not np.all(np.isfinite(mesh.vertices)):
        raise UserError(f"{path}: the mesh has NaN or infinite vertices")
    extent = float(mesh.extents.max())
    if extent > MAX_EXTENT_M:
        raise UserError(
            f"{path}: largest extent {extent:.3g} m exceeds {MAX_EXTENT_M} m; "
            "if the file is in millimetres, use --scale 0.001"
        )
    if extent <= 1e-4:
        raise UserError(f"{path}: the mesh is degenerate (largest extent {extent:.2g} m)")
    spans = principal_spans(np.asarray(mesh.vertices)[np.unique(mesh.faces)])
    if spans[2] < MIN_THICKNESS_M:
        raise UserError(
            f"{path}: the mesh is flat or a line ({1000 * spans[2]:.2f} mm across at its thinnest); an object "
            f"needs a thickness of at least {1000 * MIN_THICKNESS_M:.0f} mm"
        )
    return mesh


def principal_spans(points: np.ndarray) -> np.ndarray:
    """(3,) the extents (m) of points (m, 3) along their principal axes, largest first."""
    centred = points - points.mean(axis=0)
    _, _, axes = np.linalg.svd(centred, full_matrices=False)
    return np.sort(np.ptp(centred @ axes.T, axis=0))[::-1] if len(points) > 1 else np.zeros(3)


def make_watertight(mesh, pitch_fraction: float = 1 / 80):
    """Returns a watertight, outward-facing version of a mesh.

    In order: as it is, when it is one closed surface; welded (a scan split at texture seams) and
    with small holes filled; the union of its pieces when they are closed (a file of overlapping
    parts: the union drops the interior faces); otherwise remeshed from a filled voxel grid.
    """
    import trimesh

    def closed(m):
        return m.is_watertight and m.is_winding_consistent

    def outward(m):
        if m.volume < 0:
            m.invert()
        return m

    m = mesh.copy()
    if closed(m) and len(m.split(only_watertight=False)) == 1:
        return outward(m)
    m.merge_vertices(merge_tex=True, merge_norm=True)
    m.update_faces(m.nondegenerate_faces())
    m.update_faces(m.unique_faces())
    m.remove_unreferenced_vertices()
    trimesh.repair.fill_holes(m)
    trimesh.repair.fix_normals(m)
    pieces = m.split(only_watertight=False)
    if len(pieces) == 1 and closed(m):
        return outward(m)
    if all(closed(p) for p in pieces):
        return _union([outward(p) for p in pieces])
    from scipy import ndimage

    pitch = float(m.extents.max()) * pitch_fraction
    voxels = m.voxelized(pitch)
    k = SEAL_VOXELS
    shell = np.pad(voxels.matrix, k + 1)
    # Seal the surface's small holes (dilate, fill the inside, erode back), so that the inside of a
    # leaky shell fills; what was surface stays.
    sealed = ndimage.binary_dilation(shell, iterations=k)
    solid = ndimage.binary_erosion(ndimage.binary_fill_holes(sealed), iterations=k, border_value=0) | shell
    remeshed = trimesh.voxel.ops.matrix_to_marching_cubes(solid)
    # marching cubes works in (padded) voxel indices; map back to metres.
    remeshed.apply_translation(-float(k + 1) * np.ones(3))
    remeshed.apply_transform(voxels.transform)
    remeshed = trimesh.smoothing.filter_taubin(remeshed, iterations=10)
    remeshed.merge_vertices()
    return outward(remeshed)


# CoACD is native code that can abort the whole process (measured: std::length_error on a textured
# household scan, exit 134) or run for minutes: it runs in a child process with this time limit (s),
# and on a crash or a time-out once more with the coarser, faster FALLBACK settings; when that fails
# too the object is refused with the reason, and the process goes on.
COACD_TIMEOUT_S = 300.0
FALLBACK = Decomposition(threshold=0.08, max_parts=16, preprocess_resolution=30, mcts_iterations=60, mcts_nodes=12)


def _coacd_child(conn, vertices, faces, s: Decomposition) -> None:
    import coacd

    coacd.set_log_level("error")
    parts = coacd.run_coacd(
        coacd.Mesh(vertices, faces),
        threshold=s.threshold,
        max_convex_hull=s.max_parts,
        preprocess_resolution=s.preprocess_resolution,
        mcts_iterations=s.mcts_iterations,
        mcts_nodes=s.mcts_nodes,
        mcts_max_depth=s.mcts_max_depth,
        seed=s.seed,
    )
    conn.send([(np.asarray(v, float), np.asarray(f, np.int64)) for v, f in parts])
    conn.close()


def _coacd_isolated(vertices, faces, s: Decomposition, timeout_s: float):
    """(parts [(vertices, faces)], None) from CoACD in a child process, or (None, why it failed)."""
    import multiprocessing

    # "spawn": the parent holds Drake's and BLAS's threads, which a forked child must not inherit.
    ctx = multiprocessing.get_context("spawn")
    receive, send = ctx.Pipe(duplex=False)
    child = ctx.Process(target=_coacd_child, args=(send, vertices, faces, s), daemon=True)
    child.start()
    send.close()
    parts, why = None, None
    try:
        if receive.poll(timeout_s):
            parts = receive.recv()
        else:
            why = f"timed out after {timeout_s:.0f} s"
    except (EOFError, OSError):
        pass
    child.join(5.0)
    if child.is_alive():
        child.kill()
        child.join()
    if parts is None and why is None:
        why = f"crashed (exit code {child.exitcode})"
    return parts, why


def decompose(mesh, settings: Decomposition | None = None, timeout_s: float = COACD_TIMEOUT_S) -> tuple[list, float]:
    """Returns (convex parts as trimeshes, seconds taken) of a watertight mesh, by CoACD in a child
    process (settings, then FALLBACK on a crash or a time-out); UserError when both fail."""
    import trimesh

    s = settings or Decomposition()
    t0 = time.perf_counter()
    vertices, faces = np.asarray(mesh.vertices, float), np.asarray(mesh.faces, np.int64)
    parts, why = _coacd_isolated(vertices, faces, s, timeout_s)
    if parts is None:
        print(f"convex decomposition: CoACD {why}; trying coarser settings", file=sys.stderr, flush=True)
        parts, why_again = _coacd_isolated(vertices, faces, FALLBACK, timeout_s)
        if parts is None:
            raise UserError(f"convex decomposition failed: CoACD {why}, and with coarser settings {why_again}")
    hulls = []
    for v, f in parts:
        # CoACD can return a sliver of 3 points: no volume, and no hull to take.
        if len(np.unique(np.round(v, 9), axis=0)) < 4:
            continue
        try:
            hull = trimesh.Trimesh(v, f).convex_hull
        except Exception:  # noqa: BLE001 - qhull's error on a flat part
            continue
        if hull.volume > 1e-12:
            hulls.append(hull)
    return hulls, time.perf_counter() - t0


def inertia_of(mesh, mass: float) -> tuple[np.ndarray, np.ndarray]:
    """Returns (p_OCm (3,), I_Cm (3, 3)): centre of mass and rotational inertia about it, for a
    uniform solid of the mesh's shape and the given mass."""
    mesh = mesh.copy()
    mesh.density = 1.0
    com = np.asarray(mesh.center_mass)
    inertia = np.asarray(mesh.moment_inertia) * (mass / mesh.mass)
    return com, inertia


def _f(x: float) -> str:
    s = f"{x:.9g}"
    return "0" if s == "-0" else s


def support_points(mesh, n: int = 48, radius: float = 1e-3) -> np.ndarray:
    """Returns (k, 3) centres of small support spheres at the vertices of the mesh's convex hull.

    Point contact gives one contact point per pair of geometries, so a flat face resting on the
    table rocks on a single point; spheres at the hull's corners (the corners of every face a
    stable pose can rest on) give the table several support points, as Drake's YCB models do.
    Farthest-point subsampled to at most n, pulled in by `radius` towards the centroid.
    """
    v = np.asarray(mesh.convex_hull.vertices)
    chosen = [int(np.argmin(v[:, 2]))]
    d = np.linalg.norm(v - v[chosen[0]], axis=1)
    while len(chosen) < min(n, len(v)):
        k = int(np.argmax(d))
        chosen.append(k)
        d = np.minimum(d, np.linalg.norm(v - v[k], axis=1))
    c = v.mean(axis=0)
    p = v[chosen]
    u = (c - p) / np.linalg.norm(c - p, axis=1, keepdims=True)
    return p + radius * u


def object_sdf(
    name: str, mass: float, com, inertia, visual_uri: str, part_uris: list[str], supports=None, color=None
) -> str:
    """Returns the SDF text of a one-body object: a mesh visual, convex-part collisions and
    support spheres (1 mm) at the points `supports` (k, 3)."""
    I_C = inertia
    rgba = " ".join(_f(c) for c in (color or (0.8, 0.55, 0.3, 1.0)))
    collisions = "".join(
        f'      <collision name="part_{k:02d}">\n'
        f"        <geometry><mesh><uri>{uri}</uri><drake:declare_convex/></mesh></geometry>\n"
        f"      </collision>\n"
        for k, uri in enumerate(part_uris)
    )
    collisions += "".join(
        f'      <collision name="support_{k:02d}"><pose>{" ".join(_f(c) for c in p)} 0 0 0</pose>'
        "<geometry><sphere><radius>0.001</radius></sphere></geometry></collision>\n"
        for k, p in enumerate(supports if supports is not None else [])
    )
    return (
        '<?xml version="1.0"?>\n'
        "<!-- Generated by pipeline/objects.py. Collision: CoACD convex parts of the visual mesh. -->\n"
        '<sdf version="1.9" xmlns:drake="http://drake.mit.edu">\n'
        f'  <model name="{name}">\n'
        f'    <link name="{name}">\n'
        "      <inertial>\n"
        f"        <pose>{' '.join(_f(c) for c in com)} 0 0 0</pose>\n"
        f"        <mass>{_f(mass)}</mass>\n"
        f"        <inertia><ixx>{_f(I_C[0, 0])}</ixx><ixy>{_f(I_C[0, 1])}</ixy><ixz>{_f(I_C[0, 2])}</ixz>"
        f"<iyy>{_f(I_C[1, 1])}</iyy><iyz>{_f(I_C[1, 2])}</iyz><izz>{_f(I_C[2, 2])}</izz></inertia>\n"
        "      </inertial>\n"
        '      <visual name="visual">\n'
        f"        <geometry><mesh><uri>{visual_uri}</uri></mesh></geometry>\n"
        f"        <material><diffuse>{rgba}</diffuse></material>\n"
        "      </visual>\n"
        f"{collisions}"
        "    </link>\n"
        "  </model>\n"
        "</sdf>\n"
    )


def stable_poses(mesh, com=None, max_poses: int = 6, min_margin: float = 0.004) -> np.ndarray:
    """Returns (k, 4, 4) X_WO that rest the mesh on z = 0 in its stable poses, most probable first.

    A pose counts when the centre of mass projects at least `min_margin` inside the support polygon
    (the convex hull's points on the table): a cylinder on its side rests on a line and rolls away
    at a touch, so it is left out unless nothing else is stable.
    """
    import trimesh
    from scipy.spatial import ConvexHull

    com = mesh.center_mass if com is None else com
    transforms, probs = trimesh.poses.compute_stable_poses(mesh, center_mass=com, n_samples=1, threshold=0.0)
    hull = np.asarray(mesh.convex_hull.vertices)
    margins = []
    for X in transforms:
        v = hull @ X[:3, :3].T + X[:3, 3]
        c = X[:3, :3] @ com + X[:3, 3]
        support = v[v[:, 2] < v[:, 2].min() + 5e-4, :2]
        try:
            h = ConvexHull(support)
            # Distance from the COM's projection to the nearest edge (positive inside).
            margin = float(-(h.equations[:, :2] @ c[:2] + h.equations[:, 2]).max())
        except Exception:  # fewer than three support points, or collinear: a line or a point
            margin = 0.0
        margins.append(margin)
    margins = np.array(margins)
    order = [k for k in np.argsort(-probs) if margins[k] >= min_margin] or [int(np.argmax(margins))]
    return np.asarray(transforms)[order[:max_poses]]


def _upright(mesh) -> np.ndarray:
    X = np.eye(4)
    X[2, 3] = -mesh.bounds[0, 2]
    return X[None]


def _sdf_for(name: str, mesh, mass: float, part_uris: list[str], visual_uri: str | None) -> str:
    com, inertia = inertia_of(mesh, mass)
    return object_sdf(name, mass, com, inertia, visual_uri or f"{name}.obj", part_uris, support_points(mesh))


def _write_object_folder(folder: Path, name: str, mesh, parts, mass, meta: dict, visual_uri=None) -> None:
    """Writes mesh, parts, SDF and meta.json into `folder` through a temporary folder (no half results)."""
    with atomic_folder(folder) as tmp:
        (tmp / "parts").mkdir()
        mesh.export(tmp / f"{name}.obj", include_normals=True)
        part_uris = []
        for k, part in enumerate(parts):
            part.export(tmp / "parts" / f"part_{k:02d}.obj")
            part_uris.append(f"parts/part_{k:02d}.obj")
        (tmp / f"{name}.sdf").write_text(_sdf_for(name, mesh, mass, part_uris, visual_uri))
        (tmp / "meta.json").write_text(json.dumps(meta, indent=2) + "\n")


def verify_rest_poses(model: "ObjectModel", candidates: np.ndarray, tol_m: float = 0.004, tol_deg: float = 3.0):
    """Returns (poses (k, 4, 4), report): the candidate X_WO in which the object, let go 0.5 mm above
    the table, stays within tol_m and tol_deg after one second of simulation."""
    from pipeline.scenario import load_scenario
    from pipeline.simulate import settle_object

    scenario = load_scenario()
    kept, report = [], []
    for X in candidates:
        X0 = X.copy()
        X0[2, 3] += 5e-4
        Y = settle_object(scenario, model, X0, duration=1.0)
        moved = float(np.linalg.norm(Y[:3, 3] - X0[:3, 3]))
        angle = float(np.degrees(np.arccos(np.clip((np.trace(X0[:3, :3].T @ Y[:3, :3]) - 1) / 2, -1, 1))))
        ok = moved < tol_m and angle < tol_deg
        report.append({"moved_m": round(moved, 5), "turned_deg": round(angle, 3), "stable": ok})
        if ok:
            kept.append(X)
    return np.asarray(kept).reshape(-1, 4, 4), report


def _settled_meta(folder: Path, name: str, rest: str, mass: float, meta: dict) -> None:
    """Computes the object's resting poses, checks them in simulation and records them in meta.json."""
    model = _load_folder(folder, name, name, meta["name"], rest, mass, meta["decomposition_s"], meta)
    poses, report = verify_rest_poses(model, model.rest_poses)
    if len(poses) == 0:
        raise UserError(f"{meta.get('source', name)}: no pose found in which the object rests on the table")
    meta = dict(meta, rest_poses=np.round(poses, 9).tolist(), rest_check=report)
    write_text_atomically(folder / "meta.json", json.dumps(meta, indent=2) + "\n")


# ----------------------------------------------------------------------------------------------
# Loading


def catalog() -> Catalog:
    """Returns the catalogue of bundled objects (models/objects/catalog.yaml)."""
    return yaml_load_typed(schema=Catalog, filename=str(models_dir() / "objects" / "catalog.yaml"))


def bundled_ids() -> list[str]:
    """Returns the ids of the bundled objects, in catalogue order."""
    return [o.id for o in catalog().objects]


def ycb_urls() -> list[str]:
    """Returns the package:// URLs of the YCB objects the project uses (models/objects/ycb.yaml)."""
    import yaml

    return list(yaml.safe_load((models_dir() / "objects" / "ycb.yaml").read_text())["objects"])


def describe(spec: str) -> dict:
    """Returns {"id", "kind", "name", "extents_m", "mass_kg"} of an object without decomposing it."""
    if spec in bundled_ids():
        meta = json.loads((models_dir() / "objects" / spec / "meta.json").read_text())
        return {
            "id": spec,
            "kind": "bundled",
            "name": meta["name"],
            "extents_m": meta["extents_m"],
            "mass_kg": meta["mass_kg"],
        }
    path = resolve_url(spec) if "://" in spec else Path(spec)
    mass, name = 0.0, path.stem
    if path.suffix.lower() == ".sdf":
        path, _, mass, name = _ycb_info(path)
    mesh = _load_mesh_file(path)
    kind = "ycb" if "drake_models/ycb" in spec else "mesh"
    return {
        "id": spec,
        "kind": kind,
        "name": name,
        "extents_m": [round(float(x), 4) for x in mesh.extents],
        "mass_kg": mass,
    }


def build_bundled(spec: ObjectSpec, settings: Decomposition | None = None) -> dict:
    """Builds one bundled object into models/objects/<id>/; returns its meta data."""
    built = SHAPES[spec.shape](spec.dims)
    # Shapes of revolution bring their own exact convex parts; the rest go through CoACD.
    mesh, parts = built if isinstance(built, tuple) else (built, None)
    mesh = make_watertight(mesh)
    if parts is None:
        parts, seconds = decompose(mesh, settings)
    else:
        seconds = 0.0
    mass = float(mesh.volume * spec.density)
    if spec.rest == "upright":
        if abs(mesh.bounds[0, 2]) > 1e-6:
            raise ValueError(f"{spec.id}: an upright shape must be built resting on z = 0")
    meta = {
        "id": spec.id,
        "name": spec.name,
        "mass_kg": round(mass, 4),
        "volume_m3": float(mesh.volume),
        "extents_m": [round(float(x), 4) for x in mesh.extents],
        "parts": len(parts),
        "decomposition_s": round(seconds, 2),
        "rest": spec.rest,
    }
    folder = models_dir() / "objects" / spec.id
    _write_object_folder(folder, spec.id, mesh, parts, mass, meta)
    _settled_meta(folder, spec.id, spec.rest, mass, meta)
    return json.loads((folder / "meta.json").read_text())


def _load_folder(
    folder: Path, name: str, source: str, display: str, rest: str, mass: float, seconds: float, meta: dict
):
    import trimesh

    mesh = trimesh.load(str(folder / f"{name}.obj"), force="mesh")
    parts = [trimesh.load(str(p), force="mesh") for p in sorted((folder / "parts").glob("part_*.obj"))]
    if meta.get("rest_poses"):
        poses = np.asarray(meta["rest_poses"], float)
    else:
        com, _ = inertia_of(mesh, mass)
        poses = _upright(mesh) if rest == "upright" else stable_poses(mesh, com)
    return ObjectModel(
        id=name,
        name=display,
        source=source,
        mesh=mesh,
        parts=parts,
        sdf_path=folder / f"{name}.sdf",
        mass=mass,
        rest_poses=poses,
        decomposition_s=seconds,
    )


def cache_dir() -> Path:
    """Returns the folder for decompositions of user meshes and YCB objects (GRASP_TRANSFER_CACHE,
    else ~/.cache/grasp-transfer)."""
    return Path(os.environ.get("GRASP_TRANSFER_CACHE") or Path.home() / ".cache" / "grasp-transfer") / "objects"


def _safe_name(text: str) -> str:
    keep = "".join(c if c.isalnum() or c in "_-" else "_" for c in text)
    return keep.strip("_")[:48] or "object"


def _ycb_info(sdf: Path) -> tuple[Path, str, float, str]:
    """Returns (visual mesh file, its URI as written, mass, model name) read from a Drake object SDF."""
    try:
        root = ET.parse(sdf).getroot()
    except ET.ParseError as e:
        raise UserError(f"{sdf}: malformed SDF ({e})") from None
    model = root.find("model")
    uri = root.find(".//visual/geometry/mesh/uri")
    mass = root.find(".//inertial/mass")
    if model is None or uri is None:
        raise UserError(f"{sdf}: no model with a mesh visual")
    text = uri.text.strip()
    mesh_path = resolve_url(text) if "://" in text else (sdf.parent / text)
    return mesh_path, text, float(mass.text) if mass is not None else 0.0, model.get("name")


def load_object(
    spec: str, scale: float = 1.0, density: float = 500.0, settings: Decomposition | None = None, mass: float = 0.0
) -> ObjectModel:
    """Returns the ObjectModel of a bundled id, a package:// URL (SDF or mesh) or a mesh file.

    User meshes and YCB objects are made watertight, decomposed and cached by content (and by scale,
    mass and density); their mass comes from the SDF where it gives one, else `mass` (kg) when
    positive, else the volume times `density` (kg/m^3). Bundled objects ignore scale, mass and
    density (their catalogue fixes them).
    """
    if not (scale > 0 and density > 0 and mass >= 0 and all(map(math.isfinite, (scale, density, mass)))):
        raise UserError(f"scale and density must be positive and mass not negative, not {scale}, {density}, {mass}")
    ids = bundled_ids()
    if spec in ids:
        folder = models_dir() / "objects" / spec
        meta = json.loads((folder / "meta.json").read_text())
        return _load_folder(
            folder, spec, spec, meta["name"], meta["rest"], meta["mass_kg"], meta["decomposition_s"], meta
        )
    if "://" in spec:
        path = resolve_url(spec)
    else:
        path = Path(spec)
        if not path.exists():
            raise UserError(f"unknown object '{spec}': not a bundled id ({', '.join(ids[:4])}, ...) nor a file")
    visual_uri, name = None, _safe_name(path.stem)
    if path.suffix.lower() in (".sdf", ".urdf"):
        mesh_path, uri, sdf_mass, name = _ycb_info(path)
        mass = sdf_mass or mass
        # Drake draws the original visual (glTF with textures; it turns glTF z-up itself).
        visual_uri = uri if "://" in uri else str(mesh_path)
        path = mesh_path
    raw = path.read_bytes() if path.is_file() else b""
    s = settings or Decomposition()
    key = hashlib.sha256(
        raw + repr((scale, dataclasses.astuple(s), PIPELINE_VERSION, path.suffix.lower(), density, mass)).encode()
    ).hexdigest()[:16]
    folder = cache_dir() / f"{name}-{key}"
    meta_path = folder / "meta.json"
    if not meta_path.is_file():
        loaded = _load_mesh_file(path, scale)
        # Preparing takes seconds to minutes: each stage says so on stderr, with the time so far.
        t_prepare = time.perf_counter()

        def stage(what: str) -> None:
            print(f"preparing {name}: {what} ({time.perf_counter() - t_prepare:.1f} s)", file=sys.stderr, flush=True)

        stage("making the surface watertight")
        mesh = make_watertight(loaded)
        stage(f"convex decomposition (CoACD, at most {COACD_TIMEOUT_S:.0f} s a try)")
        try:
            parts, seconds = decompose(mesh, s)
        except UserError as e:
            raise UserError(f"{spec}: {e}") from None
        stage(f"{len(parts)} convex parts; checking the resting poses in simulation")
        if mass <= 0:
            mass = float(mesh.volume * density)
        meta = {
            "id": name,
            "name": name,
            "source": spec,
            "mass_kg": mass,
            "extents_m": [float(x) for x in mesh.extents],
            "parts": len(parts),
            "decomposition_s": round(seconds, 2),
            "rest": "stable",
        }
        _write_object_folder(folder, name, mesh, parts, mass, meta, visual_uri=visual_uri)
        try:
            _settled_meta(folder, name, "stable", mass, meta)
        except BaseException:
            shutil.rmtree(folder, ignore_errors=True)  # nothing half-made stays in the cache
            raise
        stage("done")
    meta = json.loads(meta_path.read_text())
    if not meta.get("rest_poses"):  # an interrupted earlier preparation
        shutil.rmtree(folder, ignore_errors=True)
        return load_object(spec, scale, density, settings, mass)
    return _load_folder(folder, name, spec, meta["name"], "stable", meta["mass_kg"], meta["decomposition_s"], meta)


# ----------------------------------------------------------------------------------------------
# Clouds


def object_cloud(
    model: ObjectModel, X_WO: np.ndarray, rng: np.random.Generator, spacing: float = 0.002, table_z: float = 0.0
) -> tuple[np.ndarray, np.ndarray]:
    """Returns (p_WC (m, 3), n_W (m, 3)): a dense cloud on the object's surface in world, with the
    mesh's own (smooth-shaded) normals, without the face that rests on the table.

    About one point per `spacing`^2 of surface, uniformly at random.
    """

    mesh = model.mesh.copy()
    mesh.apply_transform(X_WO)
    points, normals = sample_surface_with_normals(mesh, max(int(mesh.area / spacing**2), 100), rng)
    on_table = (points[:, 2] < table_z + 1.5e-3) & (normals[:, 2] < -0.9)
    return points[~on_table], normals[~on_table]


def sample_surface_with_normals(mesh, n: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Returns (points (n, 3), unit normals (n, 3)) uniform on a mesh's surface, with the mesh's
    normals interpolated smoothly within faces and kept sharp across edges (a rim has two sides)."""
    import trimesh

    # smooth_shaded splits vertices at sharp edges; it also reorders faces, so sample on it directly.
    smooth = mesh.smooth_shaded
    points, faces = trimesh.sample.sample_surface(smooth, n, seed=int(rng.integers(2**31)))
    corners = smooth.faces[faces]
    bary = trimesh.triangles.points_to_barycentric(smooth.vertices[corners], points)
    normals = np.einsum("ij,ijk->ik", bary, smooth.vertex_normals[corners])
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    return points, normals


def parts_signed_distance(parts, p: np.ndarray, X_WO: np.ndarray | None = None) -> np.ndarray:
    """Returns (m,) signed distance from points p (m, 3) to the union of convex parts (negative inside).

    Exact inside a part; outside, each part's distance is bounded below by its farthest face plane,
    which is exact next to a face (what the tests of clouds on surfaces need).
    """
    if X_WO is not None:
        p = (p - X_WO[:3, 3]) @ X_WO[:3, :3]
    best = np.full(len(p), np.inf)
    for part in parts:
        n = part.face_normals
        offsets = np.einsum("ij,ij->i", n, part.triangles[:, 0])
        d = (p @ n.T - offsets).max(axis=1)
        best = np.minimum(best, d)
    return best


def cylinder_sdf(name: str, radius: float, height: float, mass: float) -> str:
    """Returns the SDF text of an upright solid cylinder (body frame at its centre, axis z)."""
    if radius <= 0 or height <= 0 or mass <= 0:
        raise ValueError("cylinder radius, height and mass must be positive")
    ixx = mass * (3 * radius**2 + height**2) / 12
    izz = 0.5 * mass * radius**2
    geometry = f"<cylinder><radius>{radius}</radius><length>{height}</length></cylinder>"
    # Point contact samples a cylinder's rim badly when it rests on a face; a ring of small spheres
    # at both ends gives the table stable support points, as Drake's YCB models do for boxes.
    spheres = "".join(
        f'      <collision name="support_{e}_{k}"><pose>{0.98 * radius * math.cos(a):.6f} '
        f"{0.98 * radius * math.sin(a):.6f} {s * (height / 2 - 1e-3):.6f} 0 0 0</pose>"
        f"<geometry><sphere><radius>1e-3</radius></sphere></geometry></collision>\n"
        for e, s in (("bottom", -1), ("top", 1))
        for k, a in enumerate(2 * math.pi * i / 8 for i in range(8))
    )
    return f"""<?xml version="1.0"?>
<sdf version="1.9">
  <model name="{name}">
    <link name="{name}">
      <inertial>
        <mass>{mass}</mass>
        <inertia><ixx>{ixx}</ixx><ixy>0</ixy><ixz>0</ixz><iyy>{ixx}</iyy><iyz>0</iyz><izz>{izz}</izz></inertia>
      </inertial>
      <visual name="visual"><geometry>{geometry}</geometry>
        <material><diffuse>0.2 0.6 0.3 1</diffuse></material></visual>
      <collision name="collision"><geometry>{geometry}</geometry></collision>
{spheres}    </link>
  </model>
</sdf>
"""


# ----------------------------------------------------------------------------------------------


def main(argv: list[str] | None = None) -> int:
    """Regenerates the bundled objects (all, or the ids given)."""
    import argparse

    parser = argparse.ArgumentParser(description="Regenerate the bundled objects in models/objects/")
    parser.add_argument("ids", nargs="*", help="object ids (default: all)")
    parser.add_argument("--sdf-only", action="store_true", help="rewrite the SDFs from the committed meshes and parts")
    args = parser.parse_args(argv)
    specs = [o for o in catalog().objects if not args.ids or o.id in args.ids]
    if args.sdf_only:
        import trimesh

        for spec in specs:
            folder = models_dir() / "objects" / spec.id
            meta = json.loads((folder / "meta.json").read_text())
            mesh = trimesh.load(str(folder / f"{spec.id}.obj"), force="mesh")
            uris = [f"parts/{p.name}" for p in sorted((folder / "parts").glob("part_*.obj"))]
            (folder / f"{spec.id}.sdf").write_text(_sdf_for(spec.id, mesh, meta["mass_kg"], uris, None))
        return 0
    total = 0.0
    for spec in specs:
        meta = build_bundled(spec)
        total += meta["decomposition_s"]
        print(
            f"{spec.id:<16} {meta['mass_kg']:.3f} kg  {' x '.join(f'{x:.3f}' for x in meta['extents_m'])} m  "
            f"{meta['parts']:>2} parts  {meta['decomposition_s']:.1f} s"
        )
    print(f"decomposition: {total:.1f} s in all")
    return 0


if __name__ == "__main__":
    sys.exit(main())
