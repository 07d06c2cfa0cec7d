"""Grasps that hold: the closing controller, one collision model for planning and physics, the table in
the plan, the holdability of a candidate, and a judge the planner cannot tune to."""

import dataclasses

import numpy as np
import pytest

from pipeline.errors import UserError
from pipeline.judge import EvaluationConfig, draw_physics, failure_mode
from pipeline.scenario import load_scenario


def test_hand_descriptions_close_every_finger_along_a_unit_flexion_direction():
    from pipeline.hand import available, load_hand

    for hand_id in available("hands"):
        hand = load_hand(hand_id)
        assert set(hand.closing.fingers) == {f.name for f in hand.fingers}, hand_id
        for finger, fc in hand.closing.fingers.items():
            d = hand.flexion_vector(finger)
            assert np.linalg.norm(d) == pytest.approx(1.0) and (d >= 0).all()
            assert 0 < fc.grip_torque, (hand_id, finger)
        # The touch torque sits above what moving a finger freely takes and below the grip.
        assert 0 < hand.closing.touch_torque < min(fc.grip_torque for fc in hand.closing.fingers.values())


def test_a_closing_section_naming_an_unknown_finger_or_joint_is_an_error(tmp_path):
    from pipeline.hand import load_hand
    from pipeline.paths import models_dir

    text = (models_dir() / "hands" / "dlr_hit_2.yaml").read_text()
    for edit, needle in (
        (text.replace("    little: {flexion", "    pinky: {flexion"), "unknown finger"),
        (text.replace("{index_j1: 1.0, index_j2: 1.0}", "{index_j1: 1.0, index_j9: 1.0}"), "unknown actuated"),
    ):
        path = tmp_path / "hand.yaml"
        path.write_text(edit)
        with pytest.raises(UserError, match=needle):
            load_hand(str(path))


def test_failure_modes_name_what_happened():
    j = EvaluationConfig()
    assert failure_mode(j, 0.25, 0.25, 3, 3, 0.0) is None
    assert failure_mode(j, 0.0, 0.0, 0, 1, 0.001) == "closed on nothing"
    assert failure_mode(j, 0.0, 0.0, 0, 0, 0.05) == "pushed away"
    # Touched, then pressed out of the hand by the squeeze (before it, the object had not moved).
    assert failure_mode(j, 0.0, 0.0, 0, 0, 0.001, squeezed_m=0.065) == "squeezed out"
    assert failure_mode(j, 0.0, 0.0, 0, 0, 0.05, squeezed_m=0.065) == "pushed away"
    assert failure_mode(j, 0.02, 0.03, 1, 3, 0.0) == "slipped in lift"
    assert failure_mode(j, 0.01, 0.24, 0, 3, 0.0) == "dropped in hold"
    assert failure_mode(j, -0.3, None, 0, 0, 0.0, off_table=True) == "knocked off the table"
    # Lifted high enough but held by one finger only: not a success.
    assert failure_mode(j, 0.25, 0.25, 1, 2, 0.0) is not None


def test_the_judge_draws_its_physics_from_the_stated_ranges():
    j = EvaluationConfig()
    draws = [draw_physics(j, np.random.default_rng(s)) for s in range(200)]
    mu = np.array([d.object_friction for d in draws])
    m = np.array([d.mass_scale for d in draws])
    assert 0.5 <= mu.min() and mu.max() <= 1.0 and mu.std() > 0.1
    assert 0.8 <= m.min() and m.max() <= 1.25
    # The protocol's default localisation error.
    assert (j.pose_noise_mm, j.pose_noise_deg) == (2.0, 2.0)


def test_capacity_of_a_pinch_is_its_grip_across_and_friction_along():
    from pipeline.grasp_quality import capacity

    # Two fingers pinch across x with at most 10 N each, friction 0.3.
    c = [
        ("a", np.array([[0.01, 0, 0]]), np.array([[1.0, 0, 0]]), 10.0),
        ("b", np.array([[-0.01, 0, 0]]), np.array([[-1.0, 0, 0]]), 10.0),
    ]
    cap = capacity(c, 0.3)
    assert cap[:2] == pytest.approx([10.0, 10.0], abs=1e-6)  # along the pinch: one finger's bound
    # Across it: friction of both, up to the cone's linearisation (8 edges: cos(22.5 deg)).
    assert cap[2:] == pytest.approx([6.0] * 4, rel=0.08)
    # One finger alone (pushing along -x) balances an external push along +x, and nothing else.
    alone = capacity(c[:1], 0.3)
    assert alone[0] == pytest.approx(10.0) and alone[1:] == pytest.approx([0.0] * 5, abs=1e-9)


def _capacity_one(contacts, mu, edges, d) -> float:
    """The capacity of one candidate's patches along one direction d (3,), a programme of its own."""
    from scipy.optimize import linprog

    from pipeline.grasp_quality import _cone_forces

    if len(contacts) < 1:
        return 0.0
    G = _cone_forces(np.concatenate([c[2] for c in contacts]), mu, edges)
    m = G.shape[1]
    A_ub = np.zeros((len(contacts), m + 1))
    start = 0
    for i, c in enumerate(contacts):
        k = len(c[2]) * edges
        A_ub[i, start : start + k] = 1.0
        start += k
    cost = np.zeros(m + 1)
    cost[-1] = -1.0
    res = linprog(
        cost, A_ub=A_ub, b_ub=[c[3] for c in contacts], A_eq=np.hstack([G, d[:, None]]), b_eq=np.zeros(3),
        bounds=(0, None), method="highs",
    )  # fmt: skip
    return -res.fun if res.status == 0 else 0.0


def test_capacities_in_one_programme_are_each_candidates_own():
    from pipeline.grasp_quality import DIRECTIONS, capacities

    # Random patches on random candidates, one with no contact at all: the blocks of the one
    # programme give each candidate's capacity as its own programmes do, direction by direction.
    rng = np.random.default_rng(3)
    sets = []
    for k in range(6):
        patches = []
        for f in range(k % 4):
            m = int(rng.integers(1, 5))
            normals = rng.normal(size=(m, 3))
            patches.append((f"f{f}", rng.normal(size=(m, 3)) * 0.02, normals, float(rng.uniform(2.0, 30.0))))
        sets.append(patches)
    together = capacities(sets, 0.3)
    apart = np.array([[_capacity_one(c, 0.3, 8, d) for d in DIRECTIONS] for c in sets])
    assert together.shape == (6, 6) and np.abs(together[0]).max() == 0.0
    assert together == pytest.approx(apart, abs=1e-7)
    assert apart[1:].max() > 1.0  # the random patches do hold something somewhere


def test_same_collision_pairs_in_refinement_and_physics():
    """Whatever robot pairs the simulation collides, the refinement's collision queries check, the
    arm against its own hand included."""
    from pipeline.objects import cylinder_sdf
    from pipeline.scene import build_station
    from pipeline.workcell import Workcell

    scenario = load_scenario()
    sdf = cylinder_sdf("c", 0.03, 0.1, 0.2)
    X_WO = np.eye(4)
    X_WO[:3, 3] = [0.1, 0.0, 0.05]
    from pydrake.math import RigidTransform

    station = build_station(scenario, objects={"object": (sdf, RigidTransform(X_WO))})
    diagram = station.builder.Build()
    context = station.plant.GetMyContextFromRoot(diagram.CreateDefaultContext())
    inspector = station.plant.get_geometry_query_input_port().Eval(context).inspector()

    def robot_pairs(plant, inspector, instances):
        names = set()
        for a, b in inspector.GetCollisionCandidates():
            ba, bb = (plant.GetBodyFromFrameId(inspector.GetFrameId(g)) for g in (a, b))
            if ba.model_instance() in instances and bb.model_instance() in instances:
                names.add(tuple(sorted((ba.name(), bb.name()))))
        return names

    physics = robot_pairs(station.plant, inspector, {station.arm_model, station.hand_model})
    workcell = Workcell(scenario, sdf, X_WO)
    context = workcell.plant.GetMyContextFromRoot(workcell.contexts["check"])
    inspector = workcell.plant.get_geometry_query_input_port().Eval(context).inspector()
    checked = robot_pairs(workcell.plant, inspector, {workcell.station.arm_model, workcell.station.hand_model})
    assert physics == checked
    assert any("kuka_lwr4_link5" in p and "palm" in p for p in checked)


@pytest.mark.slow
def test_the_arm_is_solved_clear_of_its_hand():
    """The scripted grasp's wrist pose: inverse kinematics for reachability alone folds the LWR's
    link 5 into the palm (physics then pushes the hand off its plan with kilonewtons); the
    refinement's solve keeps the arm clear of its hand, or refuses the pose."""
    from pydrake.math import RigidTransform

    from pipeline.hand import load_hand
    from pipeline.objects import cylinder_sdf
    from pipeline.poses import pose_to_transform
    from pipeline.workcell import Workcell

    scenario = load_scenario()
    cfg = scenario.scripted_grasp
    X_WO = RigidTransform([*cfg.object_xy, cfg.object_height / 2]).GetAsMatrix4()
    workcell = Workcell(scenario, cylinder_sdf("c", cfg.object_radius, cfg.object_height, cfg.object_mass), X_WO)
    q_hand = load_hand("dlr_hit_2").preshape_vector()
    X = pose_to_transform(cfg.X_WH).GetAsMatrix4()
    home = np.asarray(workcell.station.arm.home, float)
    reach = workcell.solve_ik(X, q_hand, home, None)
    assert workcell.arm_violation(reach, q_hand, 0.003) == "collision (arm-hand)"
    q, why = workcell.solve_arm_clear(X, q_hand, home, 0.003, restarts=6)
    assert q is not None, why
    assert workcell.arm_violation(q, q_hand, 0.003) is None
    # The clearance solve runs within the refinement's iteration limit (a start that cannot be
    # cleared stops there): at one iteration none of the same starts clears the arm.
    assert workcell.ik_iterations == scenario.refine.ik_iterations
    assert workcell.solve_ik(X, q_hand, reach, 0.003, restarts=6, iterations=1) is None
    assert workcell.solve_ik(X, q_hand, reach, 0.003, restarts=6) is not None


@pytest.fixture(scope="module")
def glass_plan():
    from pipeline.demonstration import load_demonstration
    from pipeline.learn import learn
    from pipeline.objects import load_object, object_cloud
    from pipeline.plan import object_pose, plan

    scenario = load_scenario()
    demo = load_demonstration("rim-water_glass")
    learned = learn(demo, scenario)
    model = load_object("tea_cup_1")
    X_WO = object_pose(model, scenario.planning)
    rng = np.random.default_rng(0)
    p, n = object_cloud(model, X_WO, rng)
    return scenario, learned, plan(learned, p, n, scenario, rng)


@pytest.mark.slow
def test_no_returned_candidate_has_a_link_below_the_table(glass_plan):
    """Closed, or opened to the pre-shape it arrives with, no candidate the planner returns reaches
    below the table top: the optimiser's bound, checked here with the links' probe spheres and
    their boxes' corners."""
    from pipeline.plan import hand_setup

    scenario, learned, result = glass_plan
    kin, probes = hand_setup(learned.hand_id)
    opening = learned.hand_model.h_t_ - learned.hand_model.h_g_
    from pipeline.optimise import TABLE_ONLY

    # Closed, arriving, and on the closing fingers' sweep from one to the other.
    for f in [0.0, *scenario.planning.optimise.closing_sweep, 1.0]:
        q = kin.clamp(result.q + f * result.openings[:, None] * opening)
        X_WL = kin.links(result.X_WH, q)
        lowest = np.inf
        for i, (c, r) in enumerate(zip(probes.centres, probes.radii, strict=True)):
            if len(c):
                r = np.where(r == TABLE_ONLY, 0.0, r)  # a box's corners, at their point
                z = np.einsum("nj,kj->nk", X_WL[:, i, 2, :3], c) + X_WL[:, i, 2, 3][:, None] - r
                lowest = min(lowest, float(z.min()))
        assert lowest >= -1e-9, lowest
    assert set(np.unique(result.openings)) <= set(scenario.planning.optimise.arrival_openings)


@pytest.mark.slow
def test_a_finger_that_the_table_stops_holds_nothing(glass_plan):
    """The holdability prediction closes each finger from the hand's arrival opening, as the
    controller does, and a finger that meets the table top on the way stops there: with the table
    raised to the cup's rim, fingers that reached the cup reach nothing."""
    import copy

    from pipeline.grasp_quality import assess
    from pipeline.plan import grip_fingers

    scenario, learned, result = glass_plan
    reps = np.array([c["representative"] for c in result.clusters[:8]])
    fingers = grip_fingers(learned, result.problem.kin.hand)
    args = (result.X_WH[reps], result.q[reps], fingers, scenario.planning.hold, result.openings[reps])
    low = assess(result.problem, *args)
    assert sum(map(len, low.reached)) >= 2 * len(reps) // 2, low.reached
    raised = copy.copy(result.problem)
    raised.config = dataclasses.replace(raised.config, table_z=float(result.problem.p_WO[:, 2].max()))
    high = assess(raised, *args)
    assert sum(map(len, high.reached)) < sum(map(len, low.reached)) / 2, (low.reached, high.reached)
    assert high.holds.sum() <= low.holds.sum()


@pytest.mark.slow
def test_holdability_ranks_the_clusters_that_hold_first(glass_plan):
    """The plan's assessed clusters come in rank tiers (hold and arrive clear, hold, arrive clear,
    the rest), each tier best score first. (Whether a cluster of this one plan holds is the
    planner's figure, not this test's, and a machine's floating point changes it: of the rim
    grasp's plans on tea cup 1 at seeds 0-5 the first cluster held and arrived clear at seeds 1, 3,
    4 and 5 on an AMD EPYC (Zen 1); this fixture's seed 0 held on the machine before it.)"""
    from pipeline.grasp_quality import tiers
    from pipeline.plan import grip_fingers

    _, learned, result = glass_plan
    h = result.holdability
    assert h is not None and len(h.holds) >= 5
    reps = [c["representative"] for c in result.clusters[: len(h.holds)]]
    reach = min(2, len(grip_fingers(learned, result.problem.kin.hand)))
    tier = tiers(h, reach, result.clear[reps])
    assert (np.diff(tier) >= 0).all(), tier
    s = result.scores[reps]
    for t in np.unique(tier):
        assert (np.diff(s[tier == t]) <= 1e-12).all(), (t, s[tier == t])


@pytest.mark.slow
def test_the_assessment_goes_on_down_the_clusters_when_none_of_the_first_holds_and_arrives_clear(glass_plan):
    """A plan assesses its best `candidates` clusters and, when none of them holds and arrives clear,
    the rest too, up to max_candidates: here representatives the plan found not to (tier 1-3) come
    first, then one that does (tier 0), then more that do not."""
    from pipeline.grasp_quality import tiers
    from pipeline.plan import assess_clusters, grip_fingers

    scenario, learned, result = glass_plan
    h = result.holdability
    fingers = grip_fingers(learned, result.problem.kin.hand)
    reps = np.array([c["representative"] for c in result.clusters[: len(h.holds)]])
    tier = tiers(h, min(2, len(fingers)), result.clear[reps])
    no, yes = np.nonzero(tier > 0)[0], np.nonzero(tier == 0)[0]
    assert len(no) >= 5 and len(yes) >= 1, tier
    picked = np.concatenate([no[:3], yes[:1], no[3:5]])
    r = reps[picked]

    def assessed(candidates, max_candidates, rows=r):
        cfg = dataclasses.replace(scenario.planning.hold, candidates=candidates, max_candidates=max_candidates)
        args = (result.X_WH[rows], result.q[rows], result.openings[rows], result.clear[rows], fingers, cfg)
        return assess_clusters(result.problem, *args)

    # Two at a time: the first two do not, so all six are assessed, each as the plan assessed it.
    two = assessed(2, 100)
    assert len(two.holds) == 6
    assert two.holds.tolist() == h.holds[picked].tolist()
    np.testing.assert_allclose(two.capacity, h.capacity[picked], rtol=1e-6, atol=1e-6)
    # Bounded by max_candidates (or by the clusters there are), and off below `candidates`.
    assert len(assessed(2, 3).holds) == 3
    assert len(assessed(2, 0).holds) == 2
    assert len(assessed(2, 100, r[:3]).holds) == 3
    # The first two include the one that does: the rest are not assessed.
    assert len(assessed(2, 100, reps[np.concatenate([yes[:1], no[:5]])]).holds) == 2


def test_the_ranking_puts_what_holds_and_arrives_clear_first():
    from pipeline.grasp_quality import Holdability, rank

    scores = np.array([5.0, 4.0, 3.0, 2.0, 1.0, 0.0])
    holds = np.array([False, True, True, False, True, True])
    reached = [["thumb", "index"]] * 4 + [["thumb"], ["thumb", "index"]]
    clear = np.array([True, False, True, True, True, True])
    h = Holdability([[] for _ in scores], reached, np.zeros((6, 6)), 1.0, holds)
    # Tier 0: 2, 5 (hold, two fingers reach, clear); 1: 1 (not clear); 2: 0, 3, 4 (4 reaches with one
    # finger only, so it does not count as holding); each by score.
    assert rank(scores, h, 2, clear).tolist() == [2, 5, 1, 0, 3, 4]
    assert rank(scores, h, 1, clear).tolist() == [2, 4, 5, 1, 0, 3]


@pytest.mark.slow
def test_recording_refuses_an_object_that_moves_while_the_hand_closes(monkeypatch):
    """The closing controller stops each finger where it touches, even closing 50 times faster than a
    recording does: the bottle stays within a millimetre. Held to a threshold below that motion, the
    recorder refuses with the figure (no contact model is learned from a pushed object); and a
    pre-shape that starts inside the object is refused before anything moves."""
    import pipeline.demonstration as dm

    scenario = load_scenario()
    demo = dm.load_demonstration("pinch-coke_bottle")
    rec = demo.recording
    fast = dataclasses.replace(demo, recording=dataclasses.replace(rec, closing_speed=15.0))
    recorded, _ = dm.record(fast, scenario)
    moved_m, moved_deg = recorded.object_motion
    assert moved_m < 0.001 and moved_deg < 1.0, recorded.object_motion
    monkeypatch.setattr(dm, "MAX_RECORDED_MOTION", (moved_m / 2, moved_deg / 2))
    with pytest.raises(UserError, match=r"the object moved \d+\.\d mm and \d+\.\d degrees"):
        dm.record(demo, scenario)
    monkeypatch.undo()
    xyz = list(rec.X_PH.xyz)
    xyz[0] += 0.012
    inside = dataclasses.replace(demo, recording=dataclasses.replace(rec, X_PH=dataclasses.replace(rec.X_PH, xyz=xyz)))
    with pytest.raises(UserError, match=r"the open hand lies \d+\.\d mm inside the object"):
        dm.record(inside, scenario)


@pytest.mark.slow
def test_training_trials_rest_the_object_as_the_demonstration_did():
    from pipeline.demonstration import load_demonstration
    from pipeline.evaluate import _placement, rest_poses_of
    from pipeline.objects import load_object

    demo = load_demonstration("power-dumpling_box")
    model = load_object("dumpling_box")
    assert len(model.rest_poses) > 1
    for seed in range(4):
        assert _placement(model, seed, rest_poses_of(model, demo, "training"))[0] == demo.object.rest_pose
        other = _placement(model, seed, rest_poses_of(model, demo, "training, other poses"))[0]
        assert other != demo.object.rest_pose


def test_the_perceived_model_covers_the_cloud_and_keeps_a_mugs_cavity_open():
    """Verification's model of an object is made from its cloud alone: convex parts that cover the
    perceived surface, with a mug's cavity left open (a thumb inside the cup must find it empty), and
    a mass from the cloud's hull."""
    from pipeline.features import compute_features
    from pipeline.objects import load_object, object_cloud, parts_signed_distance
    from pipeline.optimise import SignedDistanceGrid
    from pipeline.plan import object_pose
    from pipeline.verify import perceived_parts

    scenario = load_scenario()
    model = load_object("mug_2")
    X_WO = object_pose(model, scenario.planning)
    rng = np.random.default_rng(0)
    p, n = object_cloud(model, X_WO, rng)
    features = compute_features(p, n, scenario.learning.features)
    grid = SignedDistanceGrid.from_cloud(features.p, features.n, 0.015, 0.0025)
    parts = perceived_parts(grid, features.p, False, scenario.planning.verify.parts, rng)
    assert len(parts) >= 10
    sd = parts_signed_distance(parts, features.p[::20])
    assert np.percentile(sd, 95) < 0.004, np.percentile(sd, 95)  # the surface is covered
    # The cavity: the point at mid-height farthest from the cloud (the cup's axis) is as far from
    # every part, within a few millimetres.
    from scipy.spatial import cKDTree

    lo, hi = features.p.min(axis=0), features.p.max(axis=0)
    grid_xy = np.stack(np.meshgrid(np.linspace(lo[0], hi[0], 30), np.linspace(lo[1], hi[1], 30)), -1).reshape(-1, 2)
    probes = np.c_[grid_xy, np.full(len(grid_xy), 0.5 * hi[2])]
    gap, _ = cKDTree(features.p).query(probes)
    centre = probes[np.argmax(gap)]
    assert gap.max() > 0.03  # the mug's cavity (4 cm wide)
    assert parts_signed_distance(parts, centre[None])[0] > gap.max() - 0.005


def test_the_perceived_model_follows_a_cups_curved_wall_and_leaves_the_air_beside_it_empty():
    """Convex parts cut by k-means alone fill the chord of each arc of a cup's curved wall: a 3 mm
    wall stands 7 mm thick on the model, and fingers that close on nothing at the cup press on it.
    With the cloud's normals, parts that stand more than verify.bulge proud of the surface are split:
    the air 3 mm off the perceived surface is outside every part, the surface still covered."""
    from pipeline.features import compute_features
    from pipeline.objects import load_object, object_cloud, parts_signed_distance
    from pipeline.optimise import SignedDistanceGrid
    from pipeline.plan import object_pose
    from pipeline.verify import perceived_parts

    scenario = load_scenario()
    cfg = scenario.planning.verify
    model = load_object("tea_cup_2")
    X_WO = object_pose(model, scenario.planning)
    p, n = object_cloud(model, X_WO, np.random.default_rng(0))
    features = compute_features(p, n, scenario.learning.features)
    grid = SignedDistanceGrid.from_cloud(features.p, features.n, 0.015, 0.0025)
    air = features.p[::10] + 0.003 * features.n[::10]
    air = air[air[:, 2] > 0.005]  # not the table under the foot

    def inside_fraction(normals):
        parts = perceived_parts(
            grid, features.p, False, cfg.parts, np.random.default_rng(0), normals, cfg.bulge, cfg.max_parts
        )
        covered = parts_signed_distance(parts, features.p[::20])
        assert np.percentile(covered, 95) < 0.002, np.percentile(covered, 95)
        return float(np.mean(parts_signed_distance(parts, air) < 0)), len(parts)

    chords, k = inside_fraction(None)
    following, k_split = inside_fraction(features.n)
    assert k == cfg.parts and cfg.parts < k_split <= cfg.max_parts
    assert chords > 0.2, chords  # measured 0.33
    assert following < 0.08, following  # measured 0.04


def test_the_perceived_model_weighs_the_nominal_mass_when_the_robot_is_told_it(tmp_path):
    """Verification's model weighs what the robot is told the object weighs (a herring tin's 0.33 kg,
    800 kg/m^3 over its hull); told nothing, the cloud's hull volume times the nominal density."""
    import xml.etree.ElementTree as ET

    from pipeline.features import compute_features
    from pipeline.objects import load_object, object_cloud
    from pipeline.optimise import SignedDistanceGrid
    from pipeline.plan import object_pose
    from pipeline.verify import _hull, perceived_object

    scenario = load_scenario()
    cfg = scenario.planning.verify
    model = load_object("herring_tin")
    rng = np.random.default_rng(0)
    p, n = object_cloud(model, object_pose(model, scenario.planning), rng)
    features = compute_features(p, n, scenario.learning.features)
    grid = SignedDistanceGrid.from_cloud(features.p, features.n, 0.015, 0.0025)

    def mass(folder, **kw):
        folder.mkdir()
        sdf = perceived_object(grid, features.p, False, cfg, folder, np.random.default_rng(1), **kw)
        return float(ET.parse(sdf).getroot().find(".//inertial/mass").text)

    assert mass(tmp_path / "told", mass_kg=model.mass) == pytest.approx(model.mass)
    hull_mass = _hull(features.p).volume * cfg.density
    assert mass(tmp_path / "untold") == pytest.approx(hull_mass, rel=1e-6)
    assert hull_mass < 0.6 * model.mass  # why it matters: the hull at 400 kg/m^3 is half the tin


def test_the_plan_keeps_every_joint_within_its_velocity_limits_and_closes_before_it_lifts():
    from pipeline.trajectory import MotionConfig, arm_path, from_pregrasp, grasp_plan

    rng = np.random.default_rng(3)
    limits = np.radians([110, 110, 128, 128, 204, 184, 184])
    home, via, pre = (rng.uniform(-1, 1, 7) for _ in range(3))
    approach = [pre + 0.05 * k for k in range(1, 4)]
    grasp, lift = pre + 0.2, pre + 0.5
    q_open, q_contact = np.zeros(15), np.full(15, 0.3)
    cfg = MotionConfig()
    plan = grasp_plan([home, via, pre], approach, grasp, lift, q_open, q_contact, ["thumb"], cfg, limits, 1.0)
    t = np.array([k[0] for k in plan.knots])
    assert (np.diff(t) >= 0).all() and plan.knots[plan.i_pre][1] is pre
    # The spline's peak speed stays within the limits (the knots are timed at half of them).
    path = arm_path(plan, 0.0, plan.duration, 2000)
    speed = np.abs(np.diff(path, axis=0)) / (plan.duration / 1999)
    assert (speed.max(axis=0) <= limits * 1.01).all(), speed.max(axis=0) / limits
    c = plan.closing
    assert plan.t_close == c.t_close < c.t_squeeze < c.t_squeezed == plan.t_closed < plan.t_lifted
    # The closing stage lasts as long as the longest path at 1 rad/s, at most close_s.
    assert c.t_squeeze - c.t_close <= cfg.close_s
    # The arm holds still while the hand closes and squeezes.
    still = arm_path(plan, c.t_close + 1e-6, c.t_squeezed - 1e-6, 20)
    assert np.abs(still - grasp).max() < 1e-9
    short = from_pregrasp(plan, 0.3, lift=(0.4, 1.0))
    assert np.allclose(short.knots[0][1], pre) and short.closing.t_close == pytest.approx(short.t_close)
    assert short.t_lifted - short.t_closed == pytest.approx(1.0)
    assert np.allclose(short.knots[-1][1], grasp + 0.4 * (lift - grasp))
    # Verification's default: from the pre-grasp, the plan's own lift (the one the judge executes),
    # then a short hold.
    from pipeline.verify import VerifyConfig

    assert VerifyConfig().lift_m is None
    whole = from_pregrasp(plan, 0.3)
    assert whole.t_lifted - whole.t_closed == pytest.approx(plan.t_lifted - plan.t_closed)
    assert np.allclose(whole.knots[-1][1], lift) and whole.knots[-1][0] == pytest.approx(whole.t_lifted + 0.3)


def test_the_arm_executes_from_the_pre_grasp_the_motion_the_verification_simulates():
    """The arm comes to rest at the pre-grasp, so the path from home does not carry its speed into the
    approach: from the departure on, the executed spline is the verified one (from rest at the
    pre-grasp), and without the rest it is not."""
    from pipeline.trajectory import MotionConfig, arm_path, from_pregrasp, grasp_plan

    rng = np.random.default_rng(5)
    limits = np.radians([110, 110, 128, 128, 204, 184, 184])
    home, pre = rng.uniform(-1, 1, 7), rng.uniform(-1, 1, 7)
    approach = [pre + 0.04 * k for k in range(1, 4)]
    grasp, lift = pre + 0.16, pre + 0.5
    q_open, q_contact = np.zeros(15), np.full(15, 0.3)

    def gap(cfg):
        plan = grasp_plan([home, pre], approach, grasp, lift, q_open, q_contact, ["thumb"], cfg, limits, 1.0)
        verified = from_pregrasp(plan, 0.3)
        t0, t1 = plan.knots[plan.depart][0], plan.t_close
        shift = t0 - verified.knots[verified.depart][0]
        executed = arm_path(plan, t0, t1, 50)
        simulated = arm_path(verified, t0 - shift, t1 - shift, 50)
        return plan, float(np.abs(executed - simulated).max())

    plan, d = gap(MotionConfig())
    assert d < 1e-12
    # It rests there: the arm at the pre-grasp throughout the rest, the path from home ending there.
    t_pre, t_depart = plan.knots[plan.i_pre][0], plan.knots[plan.depart][0]
    assert t_depart - t_pre == pytest.approx(MotionConfig().pregrasp_rest_s)
    assert np.abs(arm_path(plan, t_pre, t_depart, 10) - pre).max() < 1e-12
    # Without the rest, the spline runs on through the pre-grasp and departs along another path.
    _, d = gap(MotionConfig(pregrasp_rest_s=0.0))
    assert d > 1e-3


def test_a_finger_that_presses_the_hand_harder_than_the_object_has_slid_off():
    """Verification's rule for a grasp that lifts on the perceived model: it holds only if no finger
    presses the other fingers harder than the object (and than the judge's grip force)."""
    from pipeline.simulate import LiftResult
    from pipeline.verify import slid_off

    def result(on_object, on_hand):
        return LiftResult(0.25, [], True, 0.0, 0.0, finger_forces_n=on_object, finger_self_forces_n=on_hand)

    # The mug rim on tea cup 2, as measured on its perceived model: the thumb 9 N on the middle finger.
    assert slid_off(result({"thumb": 2.7, "index": 2.6}, {"thumb": 9.1, "middle": 9.1}), 1.0)
    # Fingers that brush each other while they press the object are a grip.
    assert not slid_off(result({"thumb": 12.0, "index": 6.0}, {"thumb": 0.8, "index": 0.8}), 1.0)
    assert not slid_off(result({"thumb": 12.0, "index": 6.0}, {"thumb": 5.0, "index": 5.0}), 1.0)
    assert not slid_off(result({"thumb": 12.0}, {}), 1.0)


def test_the_perceived_object_stands_offset_by_the_localisation_error_one_way_then_the_other():
    """Verification simulates the perceived object offset by the robot's stated localisation error
    (verify.pose_noise, 2 mm and 2 degrees): in the first physics by an offset about the cloud's
    centre, in the second by its inverse; [0, 0] leaves it where it was seen. The offset is drawn
    from the planner's stream: the same seed, the same offsets."""
    from pipeline.features import compute_features
    from pipeline.objects import load_object, object_cloud
    from pipeline.optimise import SignedDistanceGrid
    from pipeline.plan import object_pose
    from pipeline.verify import Verifier

    scenario = load_scenario()
    cfg = scenario.planning.verify
    assert cfg.pose_noise == [2.0, 2.0] and len(cfg.physics) == 2
    model = load_object("herring_tin")
    p, n = object_cloud(model, object_pose(model, scenario.planning), np.random.default_rng(0))
    features = compute_features(p, n, scenario.learning.features)
    grid = SignedDistanceGrid.from_cloud(features.p, features.n, 0.015, 0.0025)
    centre = 0.5 * (features.p.min(axis=0) + features.p.max(axis=0))

    def offsets(seed, sc=scenario):
        with Verifier(sc, grid, features.p, False, np.random.default_rng(seed), model.mass, features.n) as v:
            assert v.sdf is not None and len(v.X_WP) == len(v.physics)
            return v.X_WP

    X_a, X_b = offsets(5)
    p_a = X_a[:3, :3] @ centre + X_a[:3, 3]
    assert np.linalg.norm(p_a - centre) == pytest.approx(0.002, rel=1e-9)
    angle = np.degrees(np.arccos(np.clip((np.trace(X_a[:3, :3]) - 1) / 2, -1, 1)))
    assert angle == pytest.approx(2.0, rel=1e-6)
    assert np.allclose(X_a @ X_b, np.eye(4), atol=1e-12)
    assert all(np.array_equal(x, y) for x, y in zip(offsets(5), (X_a, X_b), strict=True))
    assert not np.allclose(offsets(6)[0], X_a)
    still = dataclasses.replace(scenario.planning, verify=dataclasses.replace(cfg, pose_noise=[0.0, 0.0]))
    assert all(np.array_equal(x, np.eye(4)) for x in offsets(5, dataclasses.replace(scenario, planning=still)))
