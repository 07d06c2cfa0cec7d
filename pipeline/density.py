"""Kernel densities on R^3 x SO(3) (x R^2), and on joint space (Eq. 1-4, 12), in log space.

Shaped like scikit-learn estimators: the constructor stores the bandwidths, ``fit`` stores the
kernels (attributes ending in an underscore), ``score_samples`` gives log densities (n,), ``sample``
draws. Rotations are unit quaternions (x, y, z, w); the kernel on them is the antipodal pair of
von Mises-Fisher distributions of Eq. 4, so q and -q score the same.

Measure: positions by Lebesgue measure on R^3 (m^3), orientations by the surface measure on the unit
sphere S^3 (total 2 pi^2), curvature features by Lebesgue measure on R^2. A density integrates to one
over R^3 x S^3 (x R^2). (As a density on SO(3), which S^3 covers twice, it is twice this.)
"""

import numpy as np
from scipy.spatial import cKDTree
from scipy.special import ive, logsumexp

from pipeline import _compiled

LOG_2PI = np.log(2 * np.pi)


def log_vmf_normaliser(kappa: float) -> float:
    """Returns log C4(kappa) of the von Mises-Fisher density on S^3: kappa / ((2 pi)^2 I_1(kappa)).

    Through the exponentially scaled Bessel function, so concentrations of thousands do not overflow.
    """
    kappa = float(kappa)
    if kappa < 1e-8:
        return -np.log(2 * np.pi**2)  # uniform on S^3
    return np.log(kappa) - 2 * LOG_2PI - (np.log(ive(1, kappa)) + kappa)


def log_cosh(x: np.ndarray) -> np.ndarray:
    """Returns log cosh(x), stable for large |x|."""
    a = np.abs(x)
    return a + np.log1p(np.exp(-2 * a)) - np.log(2.0)


def log_antipodal_vmf(q: np.ndarray, mu: np.ndarray, kappa: float) -> np.ndarray:
    """Returns log Theta(q | mu, kappa) of Eq. 4 for matching rows of q (n, 4) and mu (n, 4)."""
    t = np.einsum("ij,ij->i", q, mu)
    return log_vmf_normaliser(kappa) + log_cosh(kappa * t)


def sample_vmf(mu: np.ndarray, kappa: float, rng: np.random.Generator) -> np.ndarray:
    """Returns unit vectors (n, 4), one von Mises-Fisher draw on S^3 about each row of mu (n, 4).

    Wood's (1994) rejection sampler, vectorised; the sign is then flipped at random, which draws
    from the antipodal pair.
    """
    mu = np.atleast_2d(mu)
    n, p = mu.shape
    if kappa < 1e-8:
        x = rng.normal(size=(n, p))
        return x / np.linalg.norm(x, axis=1, keepdims=True)
    b = (-2 * kappa + np.sqrt(4 * kappa**2 + (p - 1) ** 2)) / (p - 1)
    x0 = (1 - b) / (1 + b)
    c = kappa * x0 + (p - 1) * np.log(1 - x0**2)
    w = np.empty(n)
    todo = np.arange(n)
    while len(todo):
        z = rng.beta((p - 1) / 2, (p - 1) / 2, len(todo))
        ww = (1 - (1 + b) * z) / (1 - (1 - b) * z)
        u = rng.random(len(todo))
        ok = kappa * ww + (p - 1) * np.log(1 - x0 * ww) - c >= np.log(u)
        w[todo[ok]] = ww[ok]
        todo = todo[~ok]
    v = rng.normal(size=(n, p))
    v -= np.einsum("ij,ij->i", v, mu)[:, None] * mu
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    out = w[:, None] * mu + np.sqrt(np.maximum(1 - w**2, 0))[:, None] * v
    sign = np.where(rng.random(n) < 0.5, 1.0, -1.0)
    return out * sign[:, None]


def _normalised_log_weights(weights, n: int) -> np.ndarray:
    w = np.ones(n) if weights is None else np.asarray(weights, float)
    if w.shape != (n,) or np.any(w < 0) or not np.any(w > 0):
        raise ValueError("weights must be (n,) non-negative, not all zero")
    with np.errstate(divide="ignore"):
        return np.log(w) - np.log(w.sum())


class PoseDensity:
    """Weighted kernel density on R^3 x S^3, optionally x R^2 (a pose with a surface feature).

    sigma_p: position bandwidth (m); kappa: concentration of the quaternion kernel; sigma_r: (2,) or
    scalar bandwidth of the feature kernel (same units as the features), None for no feature part;
    cutoff: kernels farther than cutoff * sigma_p in position are not evaluated (a neighbour search
    touches only those within it); max_neighbours: None sums every kernel within the cut-off, an
    integer only the nearest that many in position (as the authors' framework does, at most 100: an
    approximation where kernels crowd, much faster); orientation_cutoff: kernels with
    1 - |q . q_j| above it are not evaluated (the authors' framework: 0.125, where a kernel is
    below exp(-0.125 kappa) of its peak), None for none.
    """

    def __init__(
        self,
        sigma_p: float = 0.005,
        kappa: float = 200.0,
        sigma_r=None,
        cutoff: float = 5.0,
        max_neighbours=None,
        orientation_cutoff: float | None = None,
    ):
        self.sigma_p = sigma_p
        self.kappa = kappa
        self.sigma_r = sigma_r
        self.cutoff = cutoff
        self.max_neighbours = max_neighbours
        self.orientation_cutoff = orientation_cutoff

    def fit(self, p: np.ndarray, q: np.ndarray, r: np.ndarray | None = None, weights=None) -> "PoseDensity":
        """Stores the kernels: centres p (L, 3), q (L, 4) (normalised here), features r (L, 2)."""
        p = np.asarray(p, float).reshape(-1, 3)
        q = np.asarray(q, float).reshape(-1, 4)
        if len(p) == 0 or len(q) != len(p):
            raise ValueError("need at least one kernel, with as many quaternions as positions")
        self.p_ = p
        self.q_ = q / np.linalg.norm(q, axis=1, keepdims=True)
        if self.sigma_r is not None:
            if r is None:
                raise ValueError("this density has a feature part: fit needs r")
            self.r_ = np.asarray(r, float).reshape(len(p), -1)
            self.sigma_r_ = np.broadcast_to(np.asarray(self.sigma_r, float), (self.r_.shape[1],)).copy()
        else:
            self.r_ = None
        self.log_w_ = _normalised_log_weights(weights, len(p))
        self.tree_ = cKDTree(self.p_)
        self.packed_ = None
        return self

    @property
    def n_kernels(self) -> int:
        return len(self.p_)

    def to_arrays(self) -> dict:
        """The fitted kernels ({"p" (L, 3), "q" (L, 4), "r" (L, 2), "log_w" (L,), "sigma_r" (2,)}), for
        saving; from_arrays(arrays, sigma_p=, kappa=, cutoff=) rebuilds the density from them."""
        return {"p": self.p_, "q": self.q_, "r": self.r_, "log_w": self.log_w_, "sigma_r": self.sigma_r_}

    @classmethod
    def from_arrays(cls, arrays: dict, **params) -> "PoseDensity":
        """The fitted density of to_arrays' arrays and the constructor's parameters."""
        d = cls(sigma_r=arrays["sigma_r"], **params)
        d.p_, d.q_, d.r_ = arrays["p"], arrays["q"], arrays["r"]
        d.log_w_, d.sigma_r_ = arrays["log_w"], arrays["sigma_r"]
        d.tree_ = cKDTree(d.p_)
        d.packed_ = None
        return d

    def log_position_norm(self) -> float:
        """The log of the position kernel's normaliser, (2 pi sigma_p^2)^(-3/2)."""
        return -1.5 * (LOG_2PI + 2 * np.log(self.sigma_p))

    def log_kernel_constant(self) -> float:
        """The log of a kernel's normaliser without a feature part, as the compiled loop
        (pipeline._compiled) adds it: the position's and the vMF's, and the 1/2 of log cosh(kappa t)
        = kappa t + log1p(exp(-2 kappa t)) - log 2, whose other terms it sums per kernel."""
        return self.log_position_norm() + log_vmf_normaliser(self.kappa) - np.log(2.0)

    def _log_feature(self, r_query: np.ndarray, r_kernel: np.ndarray) -> np.ndarray:
        s = self.sigma_r_
        d = (r_query - r_kernel) / s
        return -0.5 * np.sum(d * d, axis=1) - 0.5 * len(s) * LOG_2PI - np.sum(np.log(s))

    def log_kernel_terms(self, p: np.ndarray, q: np.ndarray, r: np.ndarray | None = None):
        """Returns (i, j, log w_j K(x_i | mu_j)) for every query i and kernel j within the cut-off."""
        tree = cKDTree(p)
        pairs = tree.sparse_distance_matrix(self.tree_, self.cutoff * self.sigma_p, output_type="ndarray")
        i, j, d = pairs["i"], pairs["j"], pairs["v"]
        if self.orientation_cutoff is not None:
            keep = 1.0 - np.abs(np.einsum("ij,ij->i", q[i], self.q_[j])) <= self.orientation_cutoff
            i, j, d = i[keep], j[keep], d[keep]
        logk = self.log_w_[j] + self.log_position_norm() - 0.5 * (d / self.sigma_p) ** 2
        logk += log_antipodal_vmf(q[i], self.q_[j], self.kappa)
        if self.r_ is not None:
            logk += self._log_feature(r[i], self.r_[j])
        return i, j, logk

    def score_samples(self, p: np.ndarray, q: np.ndarray, r: np.ndarray | None = None) -> np.ndarray:
        """Returns log densities (n,) at poses p (n, 3), q (n, 4) (and features r (n, 2)); -inf where
        no kernel lies within the cut-off.

        Without a feature part and for 64 queries or more, the compiled grid loop evaluates it; it
        drops kernel terms below e^-64 of the largest kernel's peak (so a pose whose density lies
        that far down reads -inf) and is exact to about 1e-12 above that."""
        p = np.asarray(p, float).reshape(-1, 3)
        q = np.asarray(q, float).reshape(-1, 4)
        q = q / np.linalg.norm(q, axis=1, keepdims=True)
        if self.r_ is not None:
            if r is None:
                raise ValueError("this density has a feature part: score_samples needs r")
            r = np.asarray(r, float).reshape(len(p), -1)
        if self.max_neighbours:
            return self._score_nearest(p, q, r)
        if self.r_ is None and len(p) >= 64:
            return self._score_compiled(p, q)
        out = np.full(len(p), -np.inf)
        i, _, logk = self.log_kernel_terms(p, q, r)
        if len(i):
            order = np.argsort(i, kind="stable")
            i, logk = i[order], logk[order]
            starts = np.r_[0, np.nonzero(np.diff(i))[0] + 1]
            peak = np.maximum.reduceat(logk, starts)
            sums = np.add.reduceat(np.exp(logk - np.repeat(peak, np.diff(np.r_[starts, len(i)]))), starts)
            out[i[starts]] = peak + np.log(sums)
        return out

    def _score_compiled(self, p, q):
        """The same sum as the pair search, by the compiled grid loop (pipeline._compiled)."""
        if getattr(self, "packed_", None) is None:
            self.packed_ = _compiled.PackedDensities([self])
        return _compiled.score_poses(np.ascontiguousarray(p), np.ascontiguousarray(q), 0, *self.packed_.tables)

    def _score_nearest(self, p, q, r):
        k = min(int(self.max_neighbours), self.n_kernels)
        d, j = self.tree_.query(p, k=k, distance_upper_bound=self.cutoff * self.sigma_p)
        d, j = d.reshape(len(p), k), j.reshape(len(p), k)
        found = np.isfinite(d)
        j = np.where(found, j, 0)
        t = np.einsum("nkj,nj->nk", self.q_[j], q)
        logk = self.log_w_[j] + self.log_position_norm() - 0.5 * (np.where(found, d, 0.0) / self.sigma_p) ** 2
        logk += log_vmf_normaliser(self.kappa) + log_cosh(self.kappa * t)
        if self.r_ is not None:
            z = (r[:, None, :] - self.r_[j]) / self.sigma_r_
            logk += -0.5 * np.sum(z * z, axis=2) - 0.5 * len(self.sigma_r_) * LOG_2PI - np.sum(np.log(self.sigma_r_))
        if self.orientation_cutoff is not None:
            found &= 1.0 - np.abs(t) <= self.orientation_cutoff
        logk = np.where(found, logk, -np.inf)
        with np.errstate(invalid="ignore"):
            out = logsumexp(logk, axis=1)
        return np.where(found.any(axis=1), out, -np.inf)

    def sample(self, n: int, rng: np.random.Generator):
        """Returns (p (n, 3), q (n, 4), r (n, 2) or None) drawn from the density."""
        k = rng.choice(self.n_kernels, size=n, p=np.exp(self.log_w_))
        p = self.p_[k] + self.sigma_p * rng.normal(size=(n, 3))
        q = sample_vmf(self.q_[k], self.kappa, rng)
        r = None
        if self.r_ is not None:
            r = self.r_[k] + self.sigma_r_ * rng.normal(size=(n, self.r_.shape[1]))
        return p, q, r


class JointDensity:
    """Weighted Gaussian kernel density on joint space R^D (the hand configuration model, Eq. 12).

    sigma: scalar or (D,) bandwidths, radians.
    """

    def __init__(self, sigma=0.0157):
        self.sigma = sigma

    def fit(self, h: np.ndarray, weights=None) -> "JointDensity":
        """Stores kernels at configurations h (L, D) with the given weights."""
        h = np.atleast_2d(np.asarray(h, float))
        self.h_ = h
        self.sigma_ = np.broadcast_to(np.asarray(self.sigma, float), (h.shape[1],)).copy()
        self.log_w_ = _normalised_log_weights(weights, len(h))
        return self

    def to_arrays(self) -> dict:
        """The fitted kernels ({"h" (L, D), "log_w" (L,), "sigma" (D,)}), for saving."""
        return {"h": self.h_, "log_w": self.log_w_, "sigma": self.sigma_}

    @classmethod
    def from_arrays(cls, arrays: dict) -> "JointDensity":
        """The fitted density of to_arrays' arrays."""
        d = cls(arrays["sigma"])
        d.h_, d.log_w_, d.sigma_ = arrays["h"], arrays["log_w"], arrays["sigma"]
        return d

    def score_samples(self, h: np.ndarray) -> np.ndarray:
        """Returns log densities (n,) at configurations h (n, D)."""
        h = np.atleast_2d(np.asarray(h, float))
        d = (h[:, None, :] - self.h_[None, :, :]) / self.sigma_
        log_norm = -0.5 * len(self.sigma_) * LOG_2PI - np.sum(np.log(self.sigma_))
        return logsumexp(self.log_w_[None, :] - 0.5 * np.sum(d * d, axis=2), axis=1) + log_norm

    def sample(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """Returns configurations (n, D) drawn from the density."""
        k = rng.choice(len(self.h_), size=n, p=np.exp(self.log_w_))
        return self.h_[k] + self.sigma_ * rng.normal(size=(n, self.h_.shape[1]))
