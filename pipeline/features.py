"""Surface features of an object cloud (Sec. III-B): position, normal, principal curvatures, frame.

For every point p of a cloud: the outward normal n, the principal curvatures r = (r1, r2) and the
frame v = (p, q) whose z axis is the normal and whose x axis is the first principal direction.

Curvature here is the signed principal curvature in 1/m, from a weighted least-squares quadric fit
z = a x^2 + b x y + c y^2 + d x + e y over the neighbours within `radius` whose normals agree with
the point's (so the far side of a thin wall never enters the fit), in the tangent frame of the
point. Positive means the surface bends away from its outward normal (a sphere of radius R gives
(1/R, 1/R), a cylinder (1/R, 0), a plane (0, 0)); |r1| >= |r2|. The paper used PCL's unsigned
normal-variation values instead; curvature bandwidths are sized in the same units as r here (1/m).

Where r1 is close to r2 (planes, spheres) the principal directions, hence the frame's rotation about
the normal, are undefined: each feature carries a spin spread sigma_spin = pi exp(-100 ((r1 - r2) / r1)^2)
(pi where |r1| is near 0), by which later stages randomise that rotation, as the authors' framework does.
"""

import dataclasses

import numpy as np
from scipy.spatial import cKDTree
from scipy.spatial.transform import Rotation

# Curvatures below this (1/m; a radius of 10 m) count as flat.
FLAT_CURVATURE = 0.1


@dataclasses.dataclass
class FeatureConfig:
    # Voxel size for down-sampling the cloud before features, metres (0: keep every point).
    voxel: float = 0.0015
    # Radius of the neighbourhood for the quadric fit (and PCA normals), metres.
    radius: float = 0.015
    # Neighbours considered per point (the nearest ones, then cut at `radius`).
    max_neighbours: int = 48
    # Neighbours whose normal deviates more than this from the point's are left out, degrees.
    normal_agreement_deg: float = 60.0


@dataclasses.dataclass
class SurfaceFeatures:
    """Features of m points, all in one frame (world, usually).

    p: (m, 3) positions; n: (m, 3) outward unit normals; R: (m, 3, 3) feature frames (columns x, y, z;
    z = n, x = first principal direction); q: (m, 4) the same as unit quaternions (x, y, z, w);
    r: (m, 2) principal curvatures, 1/m, |r1| >= |r2|; spin: (m,) spread of the frame's rotation
    about its normal, radians (pi: undefined, 0: well defined).
    """

    p: np.ndarray
    n: np.ndarray
    R: np.ndarray
    q: np.ndarray
    r: np.ndarray
    spin: np.ndarray

    def __len__(self) -> int:
        return len(self.p)

    def subset(self, index) -> "SurfaceFeatures":
        return SurfaceFeatures(*(getattr(self, f.name)[index] for f in dataclasses.fields(self)))

    @property
    def X(self) -> np.ndarray:
        """(m, 4, 4) feature poses X_WF."""
        X = np.tile(np.eye(4), (len(self), 1, 1))
        X[:, :3, :3] = self.R
        X[:, :3, 3] = self.p
        return X


def voxel_downsample(points: np.ndarray, normals: np.ndarray, voxel: float) -> tuple[np.ndarray, np.ndarray]:
    """Returns one point per occupied voxel (the one nearest the voxel's centroid), with its normal."""
    if voxel <= 0 or len(points) == 0:
        return points, normals
    keys = np.floor(points / voxel).astype(np.int64)
    _, inverse = np.unique(keys, axis=0, return_inverse=True)
    inverse = inverse.ravel()
    counts = np.bincount(inverse)
    centroids = np.stack([np.bincount(inverse, weights=points[:, k]) for k in range(3)], 1) / counts[:, None]
    d = np.linalg.norm(points - centroids[inverse], axis=1)
    order = np.lexsort((d, inverse))
    first = order[np.r_[0, np.nonzero(np.diff(inverse[order]))[0] + 1]]
    return points[first], normals[first]


def tangent_basis(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Returns (t1, t2): (m, 3) unit vectors with (t1, t2, n) a right-handed orthonormal frame."""
    helper = np.where(np.abs(n[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    t1 = np.cross(helper, n)
    t1 /= np.linalg.norm(t1, axis=1, keepdims=True)
    return t1, np.cross(n, t1)


def pca_normals(points: np.ndarray, viewpoints: np.ndarray, radius: float = 0.015, k: int = 48) -> np.ndarray:
    """Returns (m, 3) unit normals by PCA of each point's neighbours within `radius`, each turned
    towards its viewpoint (m, 3) (the camera that saw the point)."""
    tree = cKDTree(points)
    d, idx = tree.query(points, k=min(k, len(points)))
    valid = d <= radius
    nb = points[idx] - points[:, None, :]
    w = valid.astype(float)
    mean = (w[..., None] * nb).sum(1) / np.maximum(w.sum(1), 1)[:, None]
    c = nb - mean[:, None, :]
    cov = np.einsum("mk,mki,mkj->mij", w, c, c)
    _, vecs = np.linalg.eigh(cov)
    n = vecs[:, :, 0]
    flip = np.einsum("ij,ij->i", n, viewpoints - points) < 0
    n[flip] *= -1
    return n


def compute_features(points: np.ndarray, normals: np.ndarray, config: FeatureConfig | None = None) -> SurfaceFeatures:
    """Returns the SurfaceFeatures of a cloud: points (m, 3) with outward unit normals (m, 3).

    The cloud is voxel down-sampled first (config.voxel), so len(result) <= m.
    """
    cfg = config or FeatureConfig()
    points = np.asarray(points, float)
    normals = np.asarray(normals, float)
    normals = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    points, normals = voxel_downsample(points, normals, cfg.voxel)
    m = len(points)
    k = min(cfg.max_neighbours, m)
    tree = cKDTree(points)
    dist, idx = tree.query(points, k=k)
    nb = points[idx] - points[:, None, :]  # (m, k, 3)
    agree = np.einsum("mj,mkj->mk", normals, normals[idx]) >= np.cos(np.radians(cfg.normal_agreement_deg))
    w = np.where((dist <= cfg.radius) & agree, np.exp(-0.5 * (dist / (0.5 * cfg.radius)) ** 2), 0.0)
    w[:, 0] = 0.0  # the point itself carries no curvature information
    t1, t2 = tangent_basis(normals)
    x = np.einsum("mkj,mj->mk", nb, t1)
    y = np.einsum("mkj,mj->mk", nb, t2)
    z = np.einsum("mkj,mj->mk", nb, normals)
    # Weighted least squares for z = a x^2 + b xy + c y^2 + d x + e y, all points at once.
    A = np.stack([x * x, x * y, y * y, x, y], axis=-1)  # (m, k, 5)
    AtW = A * w[..., None]
    M = np.einsum("mki,mkj->mij", AtW, A) + 1e-12 * np.eye(5)
    rhs = np.einsum("mki,mk->mi", AtW, z)
    ok = (w > 0).sum(1) >= 6
    coef = np.zeros((m, 5))
    coef[ok] = np.linalg.solve(M[ok], rhs[ok][..., None])[..., 0]
    a, b, c, d, e = coef.T
    # Shape operator of the graph at the origin (first fundamental form from the slope terms).
    E, F, G = 1 + d * d, d * e, 1 + e * e
    scale = 1.0 / np.sqrt(1 + d * d + e * e)
    L, Mf, N = 2 * a * scale, b * scale, 2 * c * scale
    first = np.stack([np.stack([E, F], -1), np.stack([F, G], -1)], -2)
    second = np.stack([np.stack([L, Mf], -1), np.stack([Mf, N], -1)], -2)
    S = np.linalg.solve(first, second)
    # Symmetrise (S is self-adjoint in the first fundamental form, near-symmetric here).
    S = 0.5 * (S + np.swapaxes(S, 1, 2))
    vals, vecs = np.linalg.eigh(S)
    # Outward normals: a convex surface bends away from n, so its fit has z < 0 and its curvature
    # counts positive.
    kappa = -vals
    order = np.argsort(-np.abs(kappa), axis=1)
    rows = np.arange(m)[:, None]
    kappa = kappa[rows, order]
    e1 = vecs[np.arange(m), :, order[:, 0]]  # (m, 2) first principal direction in (t1, t2)
    k1_dir = e1[:, :1] * t1 + e1[:, 1:] * t2
    k1_dir /= np.linalg.norm(k1_dir, axis=1, keepdims=True)
    y_axis = np.cross(normals, k1_dir)
    R = np.stack([k1_dir, y_axis, normals], axis=-1)
    r1, r2 = kappa[:, 0], kappa[:, 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = np.where(np.abs(r1) > FLAT_CURVATURE, (np.abs(r1) - np.abs(r2)) / np.abs(r1), 0.0)
    spin = np.where(np.abs(r1) > FLAT_CURVATURE, np.pi * np.exp(-100.0 * rel**2), np.pi)
    q = Rotation.from_matrix(R).as_quat()
    return SurfaceFeatures(p=points, n=normals, R=R, q=q, r=kappa, spin=spin)
