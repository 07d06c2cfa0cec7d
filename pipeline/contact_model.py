"""Contact models (Sec. III-C, Eq. 7-10): for each hand link, a density over its pose relative to
the surface features near it, and over those features' curvatures.

For link i at pose s_i (X_WL) in the demonstrated grasp and each object feature l with frame v_l
(X_WF) within `delta` of the link's surface: weight w = exp(-lambda d^2) (d the distance to the
closest point a_il on the link's surface), kernel centre u = v_l^-1 s_i (X_FL), feature r_l. A link
with fewer than `min_points` such features gets no model and drops out, as the paper says.
"""

import dataclasses

import numpy as np
from scipy.spatial.transform import Rotation

from pipeline.density import PoseDensity
from pipeline.features import SurfaceFeatures


@dataclasses.dataclass
class ContactModelConfig:
    # Neighbourhood delta: features within this distance of the link surface count, metres.
    delta: float = 0.01
    # lambda of the weight exp(-lambda d^2), 1/m^2 (50: almost flat inside delta, as the framework).
    weight_lambda: float = 50.0
    # Features are kept only if the link lies on their outward side (angle to it below 90 degrees).
    facing_check: bool = True
    # A link with fewer features than this gets no contact model.
    min_points: int = 50
    # Position bandwidth of the kernels, metres.
    sigma_p: float = 0.005
    # Concentration of the orientation kernels.
    kappa: float = 200.0
    # Curvature bandwidth per dimension: Scott's rule n^(-1/6) * std, times this factor...
    curvature_bandwidth_factor: float = 50.0
    # ... and at least this, 1/m.
    curvature_bandwidth_floor: float = 2.0


def _pose_of(X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return X[..., :3, 3], Rotation.from_matrix(X[..., :3, :3]).as_quat()


class ContactModel:
    """The contact model M_i of one link: a PoseDensity over (u, r) with u = X_FL.

    Attributes after fit: density_ (None when the link has too few features), n_points_, and the
    features that built it: index_ (into the object's features), distance_ (m), weights_.
    """

    def __init__(self, link: str, config: ContactModelConfig | None = None):
        self.link = link
        self.config = config or ContactModelConfig()

    def to_arrays(self) -> tuple[dict, dict]:
        """(arrays, parameters) of the fitted model, for saving: the density's kernels
        (PoseDensity.to_arrays) and {"n_points", "sigma_p", "kappa", "cutoff"}."""
        d = self.density_
        params = {"n_points": int(self.n_points_), "sigma_p": d.sigma_p, "kappa": d.kappa, "cutoff": d.cutoff}
        return d.to_arrays(), params

    @classmethod
    def from_arrays(cls, link: str, arrays: dict, params: dict, config: ContactModelConfig | None = None):
        """The fitted model of to_arrays' arrays and parameters (the features that built it are not kept)."""
        m = cls(link, config)
        m.density_ = PoseDensity.from_arrays(arrays, **{k: params[k] for k in ("sigma_p", "kappa", "cutoff")})
        m.n_points_ = params["n_points"]
        return m

    def fit(self, features: SurfaceFeatures, X_WL: np.ndarray, signed_distance) -> "ContactModel":
        """Learns from object features (in world) and the link pose X_WL (4, 4) at the grasp.

        signed_distance(p_LQ (m, 3)) -> (d (m,), p_LA (m, 3)): distance to the link surface and the
        closest point on it, in the link frame (pipeline.link_surface.LinkSurfaces).
        """
        cfg = self.config
        R_WL, p_WL = X_WL[:3, :3], X_WL[:3, 3]
        p_LQ = (features.p - p_WL) @ R_WL
        d, p_LA = signed_distance(p_LQ)
        near = np.abs(d) <= cfg.delta
        if cfg.facing_check:
            p_WA = p_LA @ R_WL.T + p_WL
            facing = np.einsum("ij,ij->i", features.n, p_WA - features.p) > 0
            near &= facing | (d <= 0)  # points inside the link face it from within
        index = np.nonzero(near)[0]
        self.index_, self.distance_ = index, d[index]
        self.n_points_ = len(index)
        self.density_ = None
        if self.n_points_ < cfg.min_points:
            return self
        self.weights_ = np.exp(-cfg.weight_lambda * np.maximum(self.distance_, 0.0) ** 2)
        X_WF = features.subset(index).X
        X_FL = np.linalg.inv(X_WF) @ X_WL
        p_FL, q_FL = _pose_of(X_FL)
        r = features.r[index]
        n = len(index)
        sigma_r = np.maximum(
            cfg.curvature_bandwidth_factor * n ** (-1 / 6) * r.std(axis=0), cfg.curvature_bandwidth_floor
        )
        self.density_ = PoseDensity(sigma_p=cfg.sigma_p, kappa=cfg.kappa, sigma_r=sigma_r).fit(
            p_FL, q_FL, r, self.weights_
        )
        return self

    @property
    def is_fitted(self) -> bool:
        return self.density_ is not None


def learn_contact_models(
    features: SurfaceFeatures, X_WL: np.ndarray, link_names: list[str], surfaces, config=None
) -> dict[str, ContactModel]:
    """Returns {link name: ContactModel} for the links that get one.

    X_WL: (L, 4, 4) link poses in world at the grasp, in the order of link_names (and of surfaces).
    """
    models = {}
    for i, name in enumerate(link_names):
        m = ContactModel(name, config).fit(features, X_WL[i], lambda p, i=i: surfaces.signed_distance(i, p))
        if m.is_fitted:
            models[name] = m
    return models
