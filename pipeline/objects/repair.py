"""A mesh file read in metres and checked (units, NaN, flatness), and made watertight: what every
user mesh and YCB object goes through before it is decomposed."""

from pathlib import Path

import numpy as np
import trimesh
from scipy import ndimage

from pipeline.errors import UserError

MESH_SUFFIXES = (".obj", ".stl", ".ply", ".gltf", ".glb", ".off")


MAX_EXTENT_M = 2.0


# The least thickness (m) of an object across its thinnest principal axis: a flat sheet or a line of
# faces has no volume for physics to hold.
MIN_THICKNESS_M = 0.001


# Holes (in voxels of the remeshing grid, extent / 80) that the remeshing seals before it fills the
# inside: a scan with a few faces missing is a solid, not a shell (measured: a 4 cm sphere with 5% of
# its faces removed came out at 9% of its volume). A mug's opening or a handle's hole is far wider.
SEAL_VOXELS = 3


def load_mesh_file(path: Path, scale: float = 1.0):
    """Returns the mesh of a file in metres (scaled), glTF's y-up turned to Drake's z-up; UserError on bad input."""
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


def union(meshes):
    return trimesh.boolean.union(meshes, engine="manifold")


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
        return union([outward(p) for p in pieces])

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
