"""Kernel densities: normalisation, symmetry, sampling, against the maths."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from pipeline.density import JointDensity, PoseDensity, log_vmf_normaliser, sample_vmf


def _random_quats(n, rng):
    q = rng.normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def test_vmf_normaliser_is_finite_at_high_concentration():
    for kappa in (1.0, 200.0, 1000.0, 5000.0):
        assert np.isfinite(log_vmf_normaliser(kappa))
    # Large kappa: the density near the mode approaches a Gaussian of variance 1/kappa in 3 dims.
    kappa = 5000.0
    assert log_vmf_normaliser(kappa) + kappa == pytest.approx(1.5 * np.log(kappa / (2 * np.pi)), abs=1e-3)


def test_orientation_kernel_integrates_to_one_over_s3(rng):
    """Monte Carlo over S^3 (area 2 pi^2) with uniform quaternions; 1% tolerance at 4e5 samples."""
    d = PoseDensity(sigma_p=1.0, kappa=10.0, cutoff=1e9).fit(np.zeros((1, 3)), _random_quats(1, rng))
    q = _random_quats(400_000, rng)
    vals = np.exp(d.score_samples(np.zeros((len(q), 3)), q) - d.log_position_norm())
    assert 2 * np.pi**2 * vals.mean() == pytest.approx(1.0, rel=0.01)


def test_pose_density_with_features_integrates_to_one(rng):
    """R^3 x S^3 x R^2 by Monte Carlo in a box that holds the mass; 5% tolerance."""
    L = 5
    d = PoseDensity(sigma_p=0.02, kappa=4.0, sigma_r=[2.0, 1.0], cutoff=6.0).fit(
        rng.uniform(-0.02, 0.02, (L, 3)), _random_quats(L, rng), rng.uniform(-2, 2, (L, 2)), rng.random(L) + 0.1
    )
    n = 400_000
    p = rng.uniform(-0.16, 0.16, (n, 3))
    r = rng.uniform(-12, 12, (n, 2))
    q = _random_quats(n, rng)
    volume = 0.32**3 * 2 * np.pi**2 * 24**2
    estimate = volume * np.exp(d.score_samples(p, q, r)).mean()
    assert estimate == pytest.approx(1.0, rel=0.05)


def test_antipodal_quaternions_score_the_same(rng):
    d = PoseDensity(kappa=300.0).fit(rng.normal(0, 0.01, (50, 3)), _random_quats(50, rng))
    p, q = rng.normal(0, 0.01, (200, 3)), _random_quats(200, rng)
    assert np.allclose(d.score_samples(p, q), d.score_samples(p, -q))


def test_samples_score_higher_than_uniform_points(rng):
    L = 200
    d = PoseDensity(sigma_p=0.005, kappa=200.0, sigma_r=1.0).fit(
        rng.uniform(-0.05, 0.05, (L, 3)), _random_quats(L, rng), rng.normal(0, 5, (L, 2))
    )
    p, q, r = d.sample(2000, rng)
    ours = d.score_samples(p, q, r)
    uniform = d.score_samples(
        rng.uniform(-0.05, 0.05, (2000, 3)), _random_quats(2000, rng), rng.normal(0, 5, (2000, 2))
    )
    assert np.all(np.isfinite(ours))
    assert np.mean(ours) > np.mean(np.where(np.isfinite(uniform), uniform, -1e3)) + 10


def test_cutoff_gives_minus_infinity_far_away(rng):
    d = PoseDensity(sigma_p=0.005).fit(np.zeros((1, 3)), [[0, 0, 0, 1.0]])
    assert d.score_samples([[0.1, 0, 0]], [[0, 0, 0, 1.0]])[0] == -np.inf
    assert np.isfinite(d.score_samples([[0.01, 0, 0]], [[0, 0, 0, 1.0]])[0])


def test_vmf_samples_concentrate_as_expected(rng):
    mu = np.tile(Rotation.from_euler("xyz", [0.3, -0.2, 1.0]).as_quat(), (20000, 1))
    kappa = 500.0
    x = sample_vmf(mu, kappa, rng)
    t = np.abs(np.einsum("ij,ij->i", x, mu))
    # E[1 - t] ~ 3 / (2 kappa) for a concentrated vMF on S^3.
    assert np.mean(1 - t) == pytest.approx(1.5 / kappa, rel=0.05)
    assert np.mean(np.einsum("ij,ij->i", x, mu) < 0) == pytest.approx(0.5, abs=0.02)


@pytest.mark.parametrize("kappa", [2.0, 500.0, 50000.0])
def test_compiled_vmf_draws_are_the_numpy_samplers_for_the_same_generator(kappa):
    """The annealing's compiled proposal draws its turns with _compiled.vmf_draw: the same samples
    as sample_vmf from a Generator in the same state, so a seed gives the same grasps either way."""
    from pipeline import _compiled

    mu = Rotation.random(500, random_state=1).as_quat()
    a = sample_vmf(mu, kappa, np.random.default_rng(5))
    b = _compiled.vmf_draw(mu, kappa, np.random.default_rng(5))
    np.testing.assert_allclose(a, b, atol=1e-12)


def test_joint_density_normalises_and_samples(rng):
    d = JointDensity(sigma=[0.1, 0.2]).fit(rng.normal(0, 0.3, (30, 2)), rng.random(30))
    h = rng.uniform(-2, 2, (400_000, 2))
    assert 16 * np.exp(d.score_samples(h)).mean() == pytest.approx(1.0, rel=0.02)
    s = d.sample(5000, rng)
    assert d.score_samples(s).mean() > d.score_samples(rng.uniform(-2, 2, (5000, 2))).mean()


def test_nearest_neighbour_evaluation_matches_the_full_sum_where_kernels_are_sparse(rng):
    L = 300
    args = (rng.uniform(-0.1, 0.1, (L, 3)), _random_quats(L, rng))
    full = PoseDensity(sigma_p=0.005, kappa=200.0).fit(*args)
    near = PoseDensity(sigma_p=0.005, kappa=200.0, max_neighbours=100).fit(*args)
    p, q, _ = full.sample(500, rng)
    assert np.allclose(full.score_samples(p, q), near.score_samples(p, q))
    far = np.full((3, 3), 1.0)
    assert np.all(near.score_samples(far, q[:3]) == -np.inf)


def test_compiled_evaluation_matches_the_pair_search(rng):
    L = 3000
    d = PoseDensity(sigma_p=0.005, kappa=200.0).fit(
        rng.uniform(-0.05, 0.05, (L, 3)), _random_quats(L, rng), weights=rng.random(L)
    )
    p, q, _ = d.sample(2000, rng)
    p = np.vstack([p, rng.uniform(-0.1, 0.1, (500, 3))])
    q = np.vstack([q, _random_quats(500, rng)])
    compiled = d.score_samples(p, q)
    i, _, logk = d.log_kernel_terms(p, q / np.linalg.norm(q, axis=1, keepdims=True))
    exact = np.full(len(p), -np.inf)
    for k in np.unique(i):
        exact[k] = np.logaddexp.reduce(logk[i == k])
    # Terms below e^-64 of the largest kernel's peak are dropped: exact above that, never above exact.
    log_peak = d.log_w_.max() + d.kappa + d.log_position_norm() + log_vmf_normaliser(d.kappa) - np.log(2.0)
    high = exact > log_peak - 40
    assert high.sum() > 1000 and (~high & np.isfinite(exact)).any()
    assert np.allclose(compiled[high], exact[high], rtol=0, atol=1e-6)
    assert np.all((compiled[~high] <= exact[~high] + 1e-8) | (compiled[~high] == -np.inf))
