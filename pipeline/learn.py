"""Learning from one demonstration: the object's features, a contact model per hand link and the
hand configuration model, and their files on disk.

A learned model directory holds model.npz (the arrays) and model.json (the demonstration, the
parameters, the versions, and per link the number of kernels), written through a temporary
directory so that nothing half-written is left.
"""

import dataclasses
import json
import time
from pathlib import Path

import numpy
import numpy as np
import pydrake
import scipy

from pipeline import __version__
from pipeline.contact_model import ContactModel, ContactModelConfig, learn_contact_models
from pipeline.demonstration import place_frames
from pipeline.errors import UserError
from pipeline.features import compute_features
from pipeline.files import atomic_folder
from pipeline.hand import load_hand
from pipeline.hand_model import HandConfigurationModel, HandModelConfig
from pipeline.kinematics import hand_geometry
from pipeline.objects import load_object
from pipeline.poses import pose_matrix
from pipeline.sensing import perceive

FORMAT_VERSION = 1


@dataclasses.dataclass
class LearnedModel:
    """Contact models by link name, the hand configuration model, and what they came from."""

    demo_name: str
    hand_id: str
    grasp_type: str
    contact_models: dict  # link name -> ContactModel (fitted)
    hand_model: HandConfigurationModel
    # Wrist poses (4, 4) of the demonstration at h_t and h_g, in world.
    X_WH_t: np.ndarray
    X_WH_g: np.ndarray
    meta: dict = dataclasses.field(default_factory=dict)
    # The fingers that closed on the object in the demonstration (they close and squeeze when the
    # grasp is executed; empty: every finger of the hand's closing section).
    grip_fingers: list = dataclasses.field(default_factory=list)

    def kernels_per_link(self) -> dict[str, int]:
        return {name: m.density_.n_kernels for name, m in self.contact_models.items()}


def demonstration_cloud(demo, scenario, partial: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Returns (points, normals) (m, 3) in world of the demonstration's object where it was at contact
    (h_g): a dense cloud of its full model, or what two simulated depth views see (partial). Seeded
    by the scenario, so learning and inspection see the same cloud."""
    model = load_object(demo.object.id)
    _, X_WO = place_frames(demo, model)
    # The hand's contacts are relative to the object where it was at contact (h_g).
    if demo.point("h_g").X_WO is not None:
        X_WO = pose_matrix(demo.point("h_g").X_WO)
    rng = np.random.default_rng(scenario.seed)
    return perceive(model, X_WO, rng, partial, scenario.sensing, scenario.learning.cloud_spacing)


def learn(demo, scenario, partial: bool = False) -> LearnedModel:
    """Returns the LearnedModel of a demonstration (pipeline.demonstration.Demonstration).

    The object's full model is sampled into a dense cloud at its demonstrated pose (without the face
    on the table), its features computed, and each link's contact model built from the hand's pose
    at h_g. partial: learn from what two simulated depth views see of it instead (pipeline.sensing;
    the paper's experiment 3). Raises UserError when the hand touches nothing.
    """
    t0 = time.perf_counter()
    cfg = scenario.learning
    hand = load_hand(demo.hand)
    if demo.hand != hand.id:
        raise UserError(f"demonstration {demo.name} is for hand {demo.hand}")
    p, n = demonstration_cloud(demo, scenario, partial)
    features = compute_features(p, n, cfg.features)
    t_features = time.perf_counter() - t0

    geometry = hand_geometry(hand.id)
    kin, surfaces = geometry.kinematics, geometry.surfaces
    X_WH_t, X_WH_g = pose_matrix(demo.point("h_t").X_WH), pose_matrix(demo.point("h_g").X_WH)
    q_t, q_g = demo.joints("h_t", hand), demo.joints("h_g", hand)
    X_WL = kin.links(X_WH_g[None], q_g[None])[0]
    contact_models = learn_contact_models(features, X_WL, hand.links, surfaces, cfg.contact_model)
    if not contact_models:
        raise UserError(
            f"demonstration {demo.name}: the hand touches nothing (no link has {cfg.contact_model.min_points} "
            f"object points within {cfg.contact_model.delta * 1000:.0f} mm)"
        )
    hand_model = HandConfigurationModel(cfg.hand_model).fit(q_t, q_g)
    meta = {
        "format": FORMAT_VERSION,
        "grasp_transfer": __version__,
        "demo": demo.name,
        "hand": hand.id,
        "grasp_type": demo.grasp_type,
        "object": demo.object.id,
        "features": len(features),
        "partial": bool(partial),
        "learning": as_plain(cfg),
        "learn_s": round(time.perf_counter() - t0, 3),
        "features_s": round(t_features, 3),
        "links": {name: int(m.n_points_) for name, m in contact_models.items()},
        "links_without_model": [name for name in hand.links if name not in contact_models],
        "grip_fingers": list(demo.grip_fingers),
        "versions": _versions(),
    }
    return LearnedModel(
        demo.name, hand.id, demo.grasp_type, contact_models, hand_model, X_WH_t, X_WH_g, meta, list(demo.grip_fingers)
    )


def as_plain(obj):
    if dataclasses.is_dataclass(obj):
        return {f.name: as_plain(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    return obj


def _versions() -> dict:
    return {"numpy": numpy.__version__, "scipy": scipy.__version__, "drake": getattr(pydrake, "__version__", "")}


def save(model: LearnedModel, folder: Path) -> None:
    """Writes model.npz and model.json into `folder` (replacing it), through a temporary folder."""
    folder = Path(folder)
    arrays = {"X_WH_t": model.X_WH_t, "X_WH_g": model.X_WH_g}
    hm = model.hand_model
    arrays.update({f"hand/{k}": v for k, v in hm.to_arrays().items()})
    links = []
    for name, m in model.contact_models.items():
        kernels, params = m.to_arrays()
        links.append({"link": name, **params})
        arrays.update({f"link/{name}/{k}": v for k, v in kernels.items()})
    meta = dict(model.meta, links_detail=links, hand_model_config=as_plain(hm.config))
    with atomic_folder(folder) as tmp:
        np.savez(tmp / "model.npz", **arrays)
        (tmp / "model.json").write_text(json.dumps(meta, indent=2) + "\n")


def load(folder: Path) -> LearnedModel:
    """Reads a learned model directory written by save(); UserError on a missing or malformed one."""
    folder = Path(folder)
    try:
        meta = json.loads((folder / "model.json").read_text())
        arrays = dict(np.load(folder / "model.npz"))
    except FileNotFoundError:
        raise UserError(f"{folder}: not a learned model (model.json and model.npz expected)") from None
    except (ValueError, OSError) as e:
        raise UserError(f"{folder}: malformed learned model ({e})") from None
    if meta.get("format") != FORMAT_VERSION:
        raise UserError(f"{folder}: model format {meta.get('format')} is not {FORMAT_VERSION}")
    contact_models = {}
    for info in meta["links_detail"]:
        name = info["link"]
        prefix = f"link/{name}/"
        kernels = {k[len(prefix) :]: v for k, v in arrays.items() if k.startswith(prefix)}
        contact_models[name] = ContactModel.from_arrays(name, kernels, info, ContactModelConfig())
    hand_arrays = {k[len("hand/") :]: v for k, v in arrays.items() if k.startswith("hand/")}
    hm = HandConfigurationModel.from_arrays(hand_arrays, HandModelConfig(**meta["hand_model_config"]))
    return LearnedModel(
        meta["demo"], meta["hand"], meta["grasp_type"], contact_models, hm, arrays["X_WH_t"], arrays["X_WH_g"], meta,
        list(meta.get("grip_fingers", [])),
    )  # fmt: skip
