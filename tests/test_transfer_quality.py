"""Quality of the transfer (issue 5), at the scenario's default settings, the ones the benchmark and
the evaluation use, ranked by the densities' score: self-transfer lands on the demonstration, a rim
grasp lands on a tea cup's rim, a handle grasp puts a finger through another mug's handle.

Each plan takes a few seconds; the model is learned once per demonstration.
"""

import functools

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from pipeline.demonstration import load_demonstration
from pipeline.learn import learn
from pipeline.objects import load_object, object_cloud
from pipeline.plan import hand_setup, object_pose, plan
from pipeline.poses import pose_matrix
from pipeline.scenario import load_scenario

SEEDS = (1, 2)
# The self-transfer's seeds: one of them may land a few millimetres further than the rest.
SELF_SEEDS = (0, 1, 2, 3)


@functools.lru_cache(maxsize=8)
def _learned(demo_name: str):
    return learn(load_demonstration(demo_name), load_scenario())


def _plan(demo_name: str, object_id: str, X_WO: np.ndarray, seed: int):
    # The densities' own ranking: these tests are about where Eq. 19 puts the hand (the holdability
    # ranking, pipeline.grasp_quality, reorders the clusters by whether they can hold).
    scenario = load_scenario(text="{planning: {hold: {rank: false}}}")
    obj = load_object(object_id)
    p, n = object_cloud(obj, X_WO, np.random.default_rng(0), spacing=scenario.planning.cloud_spacing)
    return plan(_learned(demo_name), p, n, scenario, np.random.default_rng(seed)), obj, p


def _pose_error(X_a: np.ndarray, X_b: np.ndarray) -> tuple[float, float]:
    """(metres, degrees) between two wrist poses."""
    dp = float(np.linalg.norm(X_a[:3, 3] - X_b[:3, 3]))
    return dp, float(np.degrees(Rotation.from_matrix(X_a[:3, :3].T @ X_b[:3, :3]).magnitude()))


def _error_up_to(X: np.ndarray, X_d: np.ndarray, symmetries) -> tuple[float, float]:
    """The smallest pose error, by error / (1 cm, 10 deg), over the symmetries' images of X_d."""
    errors = [_pose_error(X, S @ X_d) for S in symmetries]
    return min(errors, key=lambda e: e[0] / 0.01 + e[1] / 10)


def _turns(X_WO: np.ndarray, step_deg: float = 0.5) -> list:
    """Turns of a surface of revolution about its own vertical axis, in world."""
    out = []
    for a in np.radians(np.arange(0.0, 360.0, step_deg)):
        S = np.eye(4)
        S[:3, :3] = Rotation.from_euler("z", a).as_matrix()
        out.append(X_WO @ S @ np.linalg.inv(X_WO))
    return out


@pytest.mark.parametrize(
    ("demo_name", "symmetry", "tol_m"),
    [
        ("rim-water_glass", "turns", 0.01),
        ("pinch-coke_bottle", "turns", 0.01),
        # (handle-mug_1 is not here: recorded at rest, its index passes straight through the handle
        # and only that finger's proximal phalanx lies within 1 cm of the mug, one contact model,
        # and the best cluster of its self-transfer lands 17.6 cm off, measured 2026-12-16. Its
        # finger still goes through another mug's handle, below.)
    ],
)
def test_self_transfer_lands_on_the_demonstration(demo_name, symmetry, tol_m):
    """Learned and planned on the same object in the same place: the best cluster is within 1 cm and
    10 degrees of the demonstrated wrist pose, up to the object's symmetry (the glass and the bottle
    are surfaces of revolution), at three of four seeds, and within 2 cm at every one. (Which seed
    lands a few millimetres further is the annealing's luck, and it changes with the floating-point
    rounding of the machine's vector instructions: measured, the glass rim's best cluster at seeds
    0-5 lands 1.2-6.0 mm off but 12.7 mm at seed 1 on an AMD EPYC of family 26 with numpy's AVX-512
    loops, 1.5-8.7 mm at every seed with them turned off.)"""
    demo = load_demonstration(demo_name)
    X_WO = pose_matrix(demo.point("h_g").X_WO)
    X_d = pose_matrix(demo.point("h_g").X_WH)
    assert symmetry == "turns"
    symmetries = _turns(X_WO)
    errors = []
    for seed in SELF_SEEDS:
        result, _, _ = _plan(demo_name, demo.object.id, X_WO, seed)
        best = result.clusters[0]["representative"]
        errors.append(_error_up_to(result.X_WH[best], X_d, symmetries))
    assert all(dp < 2 * tol_m and angle < 10.0 for dp, angle in errors), errors
    assert sum(dp < tol_m for dp, _ in errors) >= len(SELF_SEEDS) - 1, errors


def _rim_links(demo_name: str, within: float = 0.004, below_rim: float = 0.002) -> set[str]:
    """The links whose demonstrated contact reaches the object's rim (its top, to within below_rim)."""
    demo = load_demonstration(demo_name)
    kin, _ = hand_setup(demo.hand)
    X_WO = pose_matrix(demo.point("h_g").X_WO)
    p, _ = object_cloud(load_object(demo.object.id), X_WO, np.random.default_rng(0), spacing=0.0015)
    top = ((p - X_WO[:3, 3]) @ X_WO[:3, :3])[:, 2].max()
    X_WL = kin.links(pose_matrix(demo.point("h_g").X_WH)[None], demo.joints("h_g", kin.hand)[None])[0]
    near = _link_contacts(kin.hand.links, X_WL, p, within)
    height = {name: ((pts - X_WO[:3, 3]) @ X_WO[:3, :3])[:, 2].max() for name, pts in near.items()}
    return {name for name, z in height.items() if z > top - below_rim}


def _link_contacts(links, X_WL: np.ndarray, p_WO: np.ndarray, within: float) -> dict:
    """{link name: (m, 3) object points within `within` of the link's surface}, links at X_WL (L, 4, 4)."""
    from pipeline.kinematics import make_hand_geometry_plant
    from pipeline.link_surface import LinkSurfaces

    kin, _ = hand_setup("dlr_hit_2")
    plant, scene_graph, model = make_hand_geometry_plant(kin.hand)
    surfaces = LinkSurfaces(plant, scene_graph, model, links)
    out = {}
    for k, name in enumerate(links):
        X = X_WL[k]
        d, _ = surfaces.signed_distance(k, (p_WO - X[:3, 3]) @ X[:3, :3])
        if np.count_nonzero(d < within) >= 5:
            out[name] = p_WO[d < within]
    return out


def test_rim_grasp_lands_on_a_tea_cups_rim():
    """A rim grasp learned on the water glass (thumb inside over the rim, index finger on the outer
    wall) and planned on a tea cup (wider, flared, 4.5 cm lower): the links that touch the glass's
    rim in the demonstration touch the cup within 3 mm of its rim's height."""
    rim_links = _rim_links("rim-water_glass")
    assert rim_links and all(name.startswith("thumb") for name in rim_links), rim_links
    obj = load_object("tea_cup_1")
    X_WO = object_pose(obj, load_scenario().planning)
    for seed in SEEDS:
        result, _, p = _plan("rim-water_glass", "tea_cup_1", X_WO, seed)
        kin, _ = hand_setup("dlr_hit_2")
        i = result.clusters[0]["representative"]
        contacts = _link_contacts(kin.hand.links, kin.links(result.X_WH[i : i + 1], result.q[i : i + 1])[0], p, 0.004)
        top = p[:, 2].max()
        on_rim = {name for name, pts in contacts.items() if pts[:, 2].max() > top - 0.003}
        assert len(on_rim & rim_links) >= min(2, len(rim_links)), (seed, sorted(on_rim), sorted(rim_links))
        assert "index_distal" in contacts or "index_middle" in contacts, (seed, sorted(contacts))


def test_handle_grasp_puts_a_finger_through_another_mugs_handle():
    """A handle grasp learned on mug 1 (round handle) and planned on mug 2 (square handle, wider
    body): a finger link's axis passes through mug 2's handle opening, in the best cluster of at
    least 2 of 6 plans (seeds 0-5). The rate is the planner's and the machine's floating point
    moves it: seeds 1 and 2 both did on one machine; on an AMD EPYC (Zen 1) seeds 1, 3 and 5 of 0-5
    do (5 of seeds 0-7), and a link passes the opening at random next to never."""
    from pipeline.objects import catalog

    dims = next(s for s in catalog().objects if s.id == "mug_2").dims
    # The opening in the object's x-z plane (pipeline.objects.shapes._cup, _handle kind 2): from the wall's
    # outer face to the outer bar, between the top and bottom bars.
    z_mid = 0.53 * dims["height"]
    x_lo = dims["r_top"]
    x_hi = dims["r_top"] - dims["wall"] / 2 + dims["handle_reach"] - dims["handle_thickness"] / 2
    z_half = dims["handle_span"] / 2 - dims["handle_thickness"] / 2
    obj = load_object("mug_2")
    X_WO = object_pose(obj, load_scenario().planning)
    X_OW = np.linalg.inv(X_WO)
    kin, probes = hand_setup("dlr_hit_2")
    hits = {}
    for seed in range(6):
        result, _, _ = _plan("handle-mug_1", "mug_2", X_WO, seed)
        i = result.clusters[0]["representative"]
        X_OL = X_OW @ kin.links(result.X_WH[i : i + 1], result.q[i : i + 1])[0]
        through = []
        for k, name in enumerate(kin.hand.links):
            axis = probes.centres[k]  # finger links: points along the capsule's axis, in L
            if name == kin.hand.base_link or len(axis) < 2:
                continue
            a, b = (X_OL[k, :3, :3] @ axis[[0, -1]].T).T + X_OL[k, :3, 3]
            if a[1] * b[1] < 0:  # crosses the handle's plane
                t = a[1] / (a[1] - b[1])
                x, z = a[0] + t * (b[0] - a[0]), a[2] + t * (b[2] - a[2])
                if x_lo < x < x_hi and abs(z - z_mid) < z_half:
                    through.append(name)
        hits[seed] = through
    assert sum(bool(t) for t in hits.values()) >= 2, hits
