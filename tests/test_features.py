"""Surface features on analytic shapes: curvatures in 1/m, outward normals, frames."""

import numpy as np
import pytest
import trimesh

from pipeline.features import FeatureConfig, compute_features, pca_normals, voxel_downsample
from pipeline.objects import sample_surface_with_normals

# Curvature tolerance: 3% of 1/R plus 0.5 /m, on the median over the shape, and 10% at the 1st and
# 99th percentiles (faceted meshes and finite neighbourhoods).


def _features(mesh, rng, n=20000):
    p, normals = sample_surface_with_normals(mesh, n, rng)
    return compute_features(p, normals)


def test_sphere_gives_one_over_r_twice(rng):
    R = 0.04
    F = _features(trimesh.creation.icosphere(5, R), rng)
    assert np.median(F.r, axis=0) == pytest.approx([1 / R, 1 / R], rel=0.03, abs=0.5)
    assert np.percentile(F.r, 1) > 0.9 / R and np.percentile(F.r, 99) < 1.1 / R
    # Umbilic: the frame's spin about the normal is undefined.
    assert np.median(F.spin) > 3.0
    # Normals point outwards.
    assert np.all(np.einsum("ij,ij->i", F.n, F.p) > 0)


def test_cylinder_gives_one_over_r_and_zero(rng):
    R = 0.03
    F = _features(trimesh.creation.cylinder(R, 0.3, sections=128), rng)
    side = (np.abs(F.p[:, 2]) < 0.1) & (np.abs(F.n[:, 2]) < 0.1)
    r = F.r[side]
    assert np.median(r[:, 0]) == pytest.approx(1 / R, rel=0.03, abs=0.5)
    assert np.median(r[:, 1]) == pytest.approx(0.0, abs=0.5)
    assert np.percentile(r[:, 0], 1) > 0.9 / R and np.percentile(np.abs(r[:, 1]), 99) < 0.1 / R
    # The first principal direction runs round the cylinder (perpendicular to its axis), and the
    # frame is well defined.
    assert np.abs(F.R[side][:, 2, 0]).max() < 0.05
    assert np.median(F.spin[side]) < 0.01
    assert np.all(np.einsum("ij,ij->i", F.n[side, :2], F.p[side, :2]) > 0)


def test_plane_gives_zero(rng):
    F = _features(trimesh.creation.box([0.3, 0.3, 0.01]), rng)
    top = (F.n[:, 2] > 0.99) & (np.abs(F.p[:, 0]) < 0.12) & (np.abs(F.p[:, 1]) < 0.12)
    assert np.abs(F.r[top]).max() < 0.5
    assert np.all(F.spin[top] == pytest.approx(np.pi))


def test_frames_are_rotations_with_z_along_the_normal(rng):
    F = _features(trimesh.creation.icosphere(3, 0.05), rng, n=3000)
    assert np.allclose(np.einsum("mji,mjk->mik", F.R, F.R), np.eye(3), atol=1e-9)
    assert np.allclose(np.linalg.det(F.R), 1.0)
    assert np.allclose(F.R[:, :, 2], F.n)
    from scipy.spatial.transform import Rotation

    assert np.allclose(Rotation.from_quat(F.q).as_matrix(), F.R, atol=1e-9)


def test_thin_wall_keeps_both_sides_apart(rng):
    """A glass wall 2.5 mm thick: the inner side's points must not bend the outer side's fit."""
    outer = trimesh.creation.cylinder(0.035, 0.1, sections=128)
    inner = trimesh.creation.cylinder(0.0325, 0.12, sections=128)
    shell = outer.difference(inner, engine="manifold")
    F = _features(shell, rng, n=40000)
    radial = np.einsum("ij,ij->i", F.n[:, :2], F.p[:, :2] / np.linalg.norm(F.p[:, :2], axis=1, keepdims=True))
    mid = np.abs(F.p[:, 2]) < 0.03
    out_side, in_side = mid & (radial > 0.99), mid & (radial < -0.99)
    # Outside convex (+1/R), inside concave (-1/R): the sign tells the sides apart.
    assert np.median(F.r[out_side, 0]) == pytest.approx(1 / 0.035, rel=0.05)
    assert np.median(F.r[in_side, 0]) == pytest.approx(-1 / 0.0325, rel=0.05)


def test_pca_normals_face_the_camera(rng):
    p, n_true = sample_surface_with_normals(trimesh.creation.icosphere(4, 0.05), 5000, rng)
    camera = np.array([0.0, 0.0, 1.0])
    seen = p[:, 2] > 0.01
    n = pca_normals(p[seen], np.tile(camera, (seen.sum(), 1)))
    assert np.median(np.einsum("ij,ij->i", n, n_true[seen])) > 0.99


def test_voxel_downsample_keeps_one_point_per_voxel(rng):
    p = rng.uniform(0, 0.01, (5000, 3))
    q, _ = voxel_downsample(p, p, 0.0025)
    assert len(q) == 64
    assert len(compute_features(p, np.tile([0, 0, 1.0], (5000, 1)), FeatureConfig(voxel=0.0025))) == 64
