"""The hand configuration model (Sec. III-D, Eq. 11-12): a density over the actuated joints near
the demonstrated approach.

h(gamma) = (1 - gamma) h_g + gamma h_t for gamma in [-beta, beta]: gamma = 0 is the configuration at
first contact h_g, gamma = 1 the one before contact h_t, and gamma < 0 extrapolates past contact
(a tighter grip). Kernels at h(gamma) weighted by exp(-alpha ||h(gamma) - h_g||^2) (the paper) or
exp(-|gamma|) (the authors' framework), with bandwidth sigma_h.
"""

import dataclasses

import numpy as np

from pipeline import _compiled
from pipeline.density import JointDensity


@dataclasses.dataclass
class HandModelConfig:
    # Range of gamma: [-beta, beta].
    beta: float = 1.0
    # Number of kernels along the approach.
    n_kernels: int = 1000
    # "framework": weights exp(-|gamma|); "paper": exp(-alpha ||h(gamma) - h_g||^2).
    weighting: str = "framework"
    # alpha of the paper's weighting, 1/rad^2.
    alpha: float = 1.0
    # Joint bandwidth, radians.
    sigma_h: float = 0.0157


class HandConfigurationModel:
    """C(h_j): fit(h_t, h_g) on actuated joints (n_actuated,); score_samples and sample like a density.

    Attributes after fit: h_t_, h_g_ (n_actuated,), gamma_ (K,), density_ (JointDensity).
    """

    def __init__(self, config: HandModelConfig | None = None):
        self.config = config or HandModelConfig()

    def fit(self, h_t: np.ndarray, h_g: np.ndarray) -> "HandConfigurationModel":
        cfg = self.config
        if cfg.weighting not in ("framework", "paper"):
            raise ValueError(f"hand_model.weighting must be 'framework' or 'paper', not {cfg.weighting!r}")
        self.h_t_ = np.asarray(h_t, float)
        self.h_g_ = np.asarray(h_g, float)
        self.gamma_ = np.linspace(-cfg.beta, cfg.beta, cfg.n_kernels)
        h = self.configuration(self.gamma_)
        if cfg.weighting == "framework":
            w = np.exp(-np.abs(self.gamma_))
        else:
            w = np.exp(-cfg.alpha * np.sum((h - self.h_g_) ** 2, axis=1))
        self.density_ = JointDensity(cfg.sigma_h).fit(h, w)
        return self

    def to_arrays(self) -> dict:
        """The fitted model ({"h_t", "h_g" (n_actuated,), "gamma" (K,)} and its JointDensity's arrays),
        for saving."""
        return {"h_t": self.h_t_, "h_g": self.h_g_, "gamma": self.gamma_, **self.density_.to_arrays()}

    @classmethod
    def from_arrays(cls, arrays: dict, config: HandModelConfig | None = None) -> "HandConfigurationModel":
        """The fitted model of to_arrays' arrays."""
        m = cls(config)
        m.h_t_, m.h_g_, m.gamma_ = arrays["h_t"], arrays["h_g"], arrays["gamma"]
        m.density_ = JointDensity.from_arrays(arrays)
        return m

    def configuration(self, gamma) -> np.ndarray:
        """Returns h(gamma): (n, n_actuated) for gamma (n,)."""
        gamma = np.atleast_1d(np.asarray(gamma, float))[:, None]
        return (1 - gamma) * self.h_g_ + gamma * self.h_t_

    def score_samples(self, h: np.ndarray) -> np.ndarray:
        """Returns log C(h): (n,) for actuated joint values h (n, n_actuated).

        The kernels lie on the line h_g + gamma (h_t - h_g), so each squared (bandwidth-scaled)
        distance is A - 2 gamma B + gamma^2 C with per-query A, B and one C, and only the kernels
        within 8 bandwidths of the closest point on the line count (the others add less than
        exp(-32) of it): the same values as the generic JointDensity, in O(n) instead of O(n K D).
        """
        d = self.density_
        log_norm = -0.5 * len(d.sigma_) * np.log(2 * np.pi) - np.sum(np.log(d.sigma_))
        return _compiled.line_density(
            np.ascontiguousarray(np.atleast_2d(h), dtype=float), self.h_g_, self.h_t_ - self.h_g_, d.sigma_,
            self.gamma_, d.log_w_, float(log_norm), 8.0,
        )  # fmt: skip

    def sample(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """Returns (n, n_actuated) configurations drawn from C (not clamped to joint limits)."""
        return self.density_.sample(n, rng)
