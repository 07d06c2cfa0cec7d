"""The query densities' compiled steps against the plain numpy they replace: the curvature match
and draw of a model kernel (Eq. 13-17, steps 2 and 4), the nearest object point within a radius
(of a query, and of every node of the signed-distance grid), and the surface agreement of a moved
contact patch."""

import numpy as np
import pytest
from scipy.spatial import cKDTree
from scipy.spatial.transform import Rotation

from pipeline import _compiled
from pipeline.query_density import _PointGrid


@pytest.fixture
def rng():
    return np.random.default_rng(11)


def _sphere(rng, n, radius=0.05):
    v = rng.normal(size=(n, 3))
    n_ = v / np.linalg.norm(v, axis=1, keepdims=True)
    return radius * n_ + [0.1, -0.05, 0.04], n_


def test_point_grid_finds_what_a_kd_tree_finds(rng):
    p, _ = _sphere(rng, 4000)
    queries = p[rng.integers(0, len(p), 3000)] + rng.normal(scale=0.004, size=(3000, 3))
    dist, index = _PointGrid(p, 0.005)(queries)
    ref_d, ref_i = cKDTree(p).query(queries, distance_upper_bound=0.005)
    np.testing.assert_array_equal(index, ref_i)
    np.testing.assert_allclose(dist[np.isfinite(ref_d)], ref_d[np.isfinite(ref_d)], rtol=1e-12)
    assert np.array_equal(np.isfinite(dist), np.isfinite(ref_d))
    assert 0.2 < np.isfinite(dist).mean() < 1.0  # some queries have no point within the radius


def test_every_grid_node_finds_the_point_a_kd_tree_finds(rng):
    # The signed-distance grid's nearest points (SignedDistanceGrid.from_cloud), each node's search
    # bounded by the point found for the node before it: the answer must be scipy's for every node,
    # in the hollow of a sphere, near it and beyond the reach, whatever the tree's leaf size.
    p, _ = _sphere(rng, 3000)
    p = np.concatenate([p, p[:50]])  # exact ties: of duplicates the first stays
    h, reach = 0.0025, 0.0125
    origin = p.min(axis=0) - reach
    dims = np.ceil((p.max(axis=0) + reach - origin) / h).astype(np.int64) + 1
    axes = [origin[k] + h * np.arange(dims[k]) for k in range(3)]
    nodes = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    ref_d, ref_i = cKDTree(p).query(nodes, distance_upper_bound=reach)
    found = np.isfinite(ref_d)
    assert 0.2 < found.mean() < 0.9
    for leaf in (1, 5, 16):
        dist, index = _compiled.grid_nearest(p, origin, h, dims, reach, leaf)
        assert np.array_equal(np.isfinite(dist), found)
        np.testing.assert_allclose(dist[found], ref_d[found], rtol=1e-12)
        same = index[found] == ref_i[found]
        # Where the tree took another point, an equally near one: the duplicate's first copy.
        other = nodes[found][~same] - p[index[found][~same]]
        np.testing.assert_allclose(np.linalg.norm(other, axis=1), ref_d[found][~same])
        assert np.all(index[found] < 3000) and np.all(index[~found] == len(p)) and same.mean() > 0.95
    # A reach beyond the whole grid: every node finds a point, the farthest as the tree does.
    dist, index = _compiled.grid_nearest(p, origin, h, dims, 1.0)
    ref_d, ref_i = cKDTree(p).query(nodes)
    np.testing.assert_allclose(dist, ref_d, rtol=1e-12)


def test_curvature_draw_is_the_inverse_transform_of_the_matching_kernels(rng):
    r_model = rng.normal(scale=[40.0, 10.0], size=(300, 2))
    log_w = np.log(rng.random(300))
    sigma = np.array([25.0, 8.0])
    r_f = rng.normal(scale=[40.0, 10.0], size=(2000, 2))
    cut = 3.0
    # The numpy it replaces: every feature against every kernel, cumulative shares against u.
    z = (r_f[:, None, :] - r_model[None]) / sigma
    d2 = (z * z).sum(axis=2)
    logk = np.where(d2 > cut**2, -np.inf, log_w[None] - 0.5 * d2)
    ok = np.isfinite(logk).any(axis=1)
    r_f, logk = r_f[ok], logk[ok]
    u = rng.random(len(r_f))
    peak = logk.max(axis=1)
    p = np.exp(logk - peak[:, None])
    cdf = np.cumsum(p, axis=1) / p.sum(axis=1, keepdims=True)
    ref_chosen = np.minimum((cdf < u[:, None]).sum(axis=1), len(r_model) - 1)
    ref_log = peak + np.log(p.sum(axis=1))
    chosen, log_total = _compiled.curvature_draw(r_f, r_model, sigma, log_w, cut**2, u)
    np.testing.assert_array_equal(chosen, ref_chosen)
    np.testing.assert_allclose(log_total, ref_log, atol=1e-12)
    # A drawn kernel is always one within the cut-off.
    assert np.isfinite(logk[np.arange(len(chosen)), chosen]).all()


def test_patch_agreement_matches_the_point_by_point_cost(rng):
    p, n = _sphere(rng, 6000)
    grid = _PointGrid(p, 0.005, n)
    # Patches of points on a 5 cm sphere about the origin of the link frame, facing out, moved to
    # poses near the object's sphere and away from it.
    p_LC, n_L = _sphere(rng, 40)
    p_LC = p_LC - [0.1, -0.05, 0.04]
    K = 500
    R_WL = Rotation.from_rotvec(rng.normal(scale=0.3, size=(K, 3))).as_matrix()
    p_WL = np.array([0.1, -0.05, 0.04]) + rng.normal(scale=0.01, size=(K, 3))
    tol = 0.25
    cost = _compiled.patch_agreement(
        p_WL, R_WL, p_LC, n_L, grid.p, grid.n, grid.origin, grid.dims, grid.start, grid.radius, grid.radius, tol
    )
    pts = np.einsum("kij,mj->kmi", R_WL, p_LC) + p_WL[:, None]
    nrm = np.einsum("kij,mj->kmi", R_WL, n_L)
    d, i = cKDTree(p).query(pts.reshape(-1, 3), distance_upper_bound=0.005)
    found = np.isfinite(d)
    mismatch = np.ones(len(d))
    mismatch[found] = 1.0 - np.einsum("ij,ij->i", nrm.reshape(-1, 3)[found], n[i[found]])
    ref = np.where(found & (mismatch <= tol), mismatch / (2 * tol), 1.0).reshape(K, -1).mean(axis=1)
    np.testing.assert_allclose(cost, ref, atol=1e-12)
    assert 0.0 < cost.min() and cost.max() <= 1.0 and cost.std() > 0.05
