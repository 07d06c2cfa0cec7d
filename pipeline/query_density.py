"""Query densities (Sec. IV-A, Eq. 13-17): where each hand link may be on a novel object.

Monte Carlo, as the paper lists it, for link i and each of K kernels:
  1. pick a surface feature (v_l, r_l) of the new object uniformly;
  2. draw u from the contact model conditioned on that curvature, M_i(u | r_l): a model kernel j with
     probability proportional to w_j N(r_l; r_j, sigma_r), then its pose (its centre, or a draw from
     its kernel);
  3. the kernel centre s = v_l R_z(theta) u, theta the feature's spin about its normal (a half turn
     at random, plus a spread where the principal directions are undefined);
  4. the kernel weight M_i(r_l) = sum_j w_j N(r_l; r_j, sigma_r).
The result is a PoseDensity on R^3 x S^3 in the object's (world) frame.

Optionally (surface_agreement, on by default; the authors' framework does the same, beyond the
paper) each kernel's weight is also multiplied by how well the link's demonstrated contact patch
fits the new surface at that pose: the patch's points and normals (held in the link frame, read
from the contact model's own kernels) are moved by the kernel's pose, and each one that finds no
object point within match_radius facing the same way costs a factor exp(-agreement_scale / m) for
m points. Without it, a link whose patch spans a rim and a wall slides down the wall.
"""

import dataclasses

import numpy as np
from scipy.spatial import cKDTree
from scipy.spatial.transform import Rotation

from pipeline import _compiled
from pipeline.density import PoseDensity, sample_vmf
from pipeline.features import SurfaceFeatures


@dataclasses.dataclass
class QueryConfig:
    # Kernels per link.
    n_kernels: int = 5000
    # Position bandwidth of the query kernels, metres.
    sigma_p: float = 0.005
    # Concentration of their orientation kernels.
    kappa: float = 200.0
    # Evaluate only the nearest this many kernels (in position) within the 5 sigma cut-off, as the
    # authors' framework does (100); 0 sums every kernel within the cut-off. Measured here: 100
    # nearest is no faster than the exact pair search in numpy (the pairs are usually fewer).
    max_neighbours: int = 0
    # Kernels whose orientation differs by more than this in 1 - |q . q_j| are not evaluated (the
    # authors' framework's cut-off; at kappa 200 such a kernel is below exp(-25) of its peak).
    orientation_cutoff: float = 0.125
    # Draw u from the chosen model kernel (True) or take its centre (False).
    sample_within_kernel: bool = False
    # Model kernels farther than this many curvature bandwidths from the feature are not chosen.
    curvature_cutoff: float = 5.0
    # Weight each kernel by how well the link's demonstrated contact patch fits the object there.
    surface_agreement: bool = True
    # Patch points checked per kernel; an object point within this radius (m) whose normal is
    # within the tolerance (1 - n . n') matches; log weight -agreement_scale * the unmatched share,
    # softened by the normal mismatch of the matched ones.
    agreement_points: int = 48
    match_radius: float = 0.005
    normal_tolerance: float = 0.25
    agreement_scale: float = 20.0


def _rot_z(theta: np.ndarray) -> np.ndarray:
    c, s = np.cos(theta), np.sin(theta)
    R = np.zeros((len(theta), 3, 3))
    R[:, 0, 0], R[:, 0, 1], R[:, 1, 0], R[:, 1, 1], R[:, 2, 2] = c, -s, s, c, 1.0
    return R


def _patch(d: PoseDensity, m: int, rng: np.random.Generator):
    """Returns (p_LC (m', 3), n_L (m', 3)): points of the demonstrated contact patch and their outward
    normals, in the link frame. Each model kernel is the link's pose in a feature frame F at a
    contact point, so that point is X_FL^-1's origin and its normal X_FL^-1's z axis."""
    k = rng.choice(d.n_kernels, size=min(m, d.n_kernels), replace=False)
    R_FL = Rotation.from_quat(d.q_[k]).as_matrix()
    p_LC = -np.einsum("nji,nj->ni", R_FL, d.p_[k])
    return p_LC, R_FL[:, 2, :]


class _PointGrid:
    """The object's points (and their normals) sorted into a grid of cells `radius` wide. Called with
    queries (m, 3), returns (distance (m,), index (m,)) of each one's nearest point closer than
    radius (inf and len(p) when none is), as a k-d tree's query with distance_upper_bound does,
    faster for many queries."""

    def __init__(self, p: np.ndarray, radius: float, n: np.ndarray | None = None):
        self.radius = float(radius)
        self.origin, self.dims, self.start, self.order = _compiled.build_grid(np.asarray(p, float), self.radius)
        # Sorted by cell, so that a column of cells is a run of contiguous points.
        self.p = np.ascontiguousarray(np.asarray(p, float)[self.order])
        self.n = None if n is None else np.ascontiguousarray(np.asarray(n, float)[self.order])

    def __call__(self, queries: np.ndarray):
        queries = np.ascontiguousarray(queries, float)
        return _compiled.nearest_within(
            queries, self.p, self.origin, self.dims, self.start, self.order, self.radius, self.radius
        )


def _log_agreement(d, p_WL, R_WL, tree, rng, cfg) -> np.ndarray:
    """Returns (K,) log weights: -agreement_scale * the mean cost of the moved patch points, a cost of
    1 for a point with no matching object point and (1 - n . n') / (2 normal_tolerance) for one with
    (tree: the features' _PointGrid, with their normals)."""
    p_LC, n_L = _patch(d, cfg.agreement_points, rng)
    cost = _compiled.patch_agreement(
        np.ascontiguousarray(p_WL, float), np.ascontiguousarray(R_WL, float), np.ascontiguousarray(p_LC),
        np.ascontiguousarray(n_L), tree.p, tree.n, tree.origin, tree.dims, tree.start, tree.radius, tree.radius,
        float(cfg.normal_tolerance),
    )  # fmt: skip
    return -cfg.agreement_scale * cost


def build_query_density(contact_model, features: SurfaceFeatures, rng: np.random.Generator, config=None, tree=None):
    """Returns (PoseDensity of link poses X_WL in world, diagnostics dict) for one link's contact model
    on a novel object's features (in world). Vectorised over kernels. tree: the features' points
    and normals in a _PointGrid of match_radius, when the caller has one."""
    cfg = config or QueryConfig()
    if cfg.surface_agreement and tree is None:
        tree = _PointGrid(features.p, cfg.match_radius, features.n)
    d = contact_model.density_
    r_model, log_w_model, sigma_r = d.r_, d.log_w_, d.sigma_r_

    # Step 1 draws a feature uniformly and step 2 needs a model kernel within the curvature cut-off:
    # drawing uniformly among the features that have one is the same distribution as drawing again
    # until one does, without the retries that cost most of the time where few features match
    # (a box's contact models on a cylinder).
    # Which features have a model kernel within the cut-off: the nearest one in the bandwidth-scaled
    # curvature plane (a tree query, instead of every feature against every kernel).
    scaled = np.broadcast_to(sigma_r, r_model.shape[1:])
    nearest, _ = cKDTree(r_model / scaled).query(features.r / scaled, distance_upper_bound=cfg.curvature_cutoff)
    candidates = np.flatnonzero(nearest <= cfg.curvature_cutoff)
    if len(candidates) == 0:
        raise ValueError(f"link {contact_model.link}: no surface feature matches its contact model")
    chosen_feature = candidates[rng.integers(0, len(candidates), cfg.n_kernels)]
    # Step 2's kernel by inverse transform, and step 4's weight M_i(r_l) up to the Gaussian's
    # constant, which normalisation removes (one compiled pass per feature over the model kernels).
    chosen_model, log_weight = _compiled.curvature_draw(
        np.ascontiguousarray(features.r[chosen_feature], float), np.ascontiguousarray(r_model, float),
        np.ascontiguousarray(np.broadcast_to(sigma_r, r_model.shape[1:]), float),
        np.ascontiguousarray(log_w_model, float), float(cfg.curvature_cutoff) ** 2,
        rng.random(len(chosen_feature)),
    )  # fmt: skip
    n = len(chosen_feature)
    if cfg.sample_within_kernel:
        p_u, q_u, _ = _draw(d, chosen_model, rng)
    else:
        p_u, q_u = d.p_[chosen_model], d.q_[chosen_model]
    R_u = Rotation.from_quat(q_u).as_matrix()
    # Spin about the feature normal: 0 or pi at random, plus the feature's spread.
    spin = features.spin[chosen_feature]
    theta = np.where(rng.random(n) < 0.5, 0.0, np.pi) + spin * rng.normal(size=n)
    R_F = features.R[chosen_feature] @ _rot_z(theta)
    p_W = features.p[chosen_feature] + np.einsum("nij,nj->ni", R_F, p_u)
    R_W = R_F @ R_u
    q_W = Rotation.from_matrix(R_W).as_quat()
    if cfg.surface_agreement:
        log_weight = log_weight + _log_agreement(d, p_W, R_W, tree, rng, cfg)
    weights = np.exp(log_weight - log_weight.max())
    density = PoseDensity(
        sigma_p=cfg.sigma_p,
        kappa=cfg.kappa,
        max_neighbours=cfg.max_neighbours or None,
        orientation_cutoff=cfg.orientation_cutoff,
    )
    density.fit(p_W, q_W, weights=weights)
    return density, {"kernels": n, "matching_features": len(candidates)}


def _draw(d: PoseDensity, k: np.ndarray, rng):
    p = d.p_[k] + d.sigma_p * rng.normal(size=(len(k), 3))
    q = sample_vmf(d.q_[k], d.kappa, rng)
    return p, q, None


def build_query_densities(model, features: SurfaceFeatures, rng: np.random.Generator, config=None, progress=None):
    """Returns {link name: PoseDensity} for every link with a contact model in a LearnedModel whose
    curvatures some surface feature of the object matches (ValueError when none does).
    progress: called as progress("query densities", links done, links) after each link."""
    cfg = config or QueryConfig()
    tree = _PointGrid(features.p, cfg.match_radius, features.n) if cfg.surface_agreement else None
    out = {}
    for i, (name, m) in enumerate(model.contact_models.items()):
        if progress is not None:
            progress("query densities", i, len(model.contact_models), name)
        try:
            out[name] = build_query_density(m, features, rng, cfg, tree)[0]
        except ValueError:
            # No surface of this object looks like what the link touched: the link is left out
            # (as a link without a contact model), the others still guide the search.
            continue
    if progress is not None:
        progress("query densities", len(model.contact_models), len(model.contact_models))
    if not out:
        raise ValueError("no surface feature of the object matches any link's contact model")
    return out
