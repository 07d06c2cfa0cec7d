"""Clouds on an object's surface (the planner's full-model observation) and the signed distance to
its convex parts."""

import numpy as np
import trimesh

from pipeline.objects.model import ObjectModel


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
