"""Transfer (Sec. IV): query densities, the batched annealing on Eq. 19, clusters."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from pipeline.demonstration import load_demonstration
from pipeline.learn import learn
from pipeline.objects import load_object, object_cloud
from pipeline.plan import plan
from pipeline.poses import pose_matrix
from pipeline.scenario import load_scenario

SMALL = "{planning: {optimise: {candidates: 60, initial_samples: 600, steps: 40}, query: {n_kernels: 2000}}}"


def _on_its_own_object(demo_name: str):
    """(scenario, demo, learned, p, n): a demonstration learned, and its object's cloud where it was."""
    scenario = load_scenario(text=SMALL)
    demo = load_demonstration(demo_name)
    learned = learn(demo, scenario)
    obj = load_object(demo.object.id)
    X_WO = pose_matrix(demo.point("h_g").X_WO)
    p, n = object_cloud(obj, X_WO, np.random.default_rng(0), spacing=scenario.planning.cloud_spacing)
    return scenario, demo, learned, p, n


@pytest.fixture(scope="module")
def handle():
    return _on_its_own_object("handle-mug_1")


@pytest.fixture(scope="module")
def pinch():
    return _on_its_own_object("pinch-coke_bottle")


def test_query_density_scores_the_demonstrated_link_pose_high(pinch):
    """On the demonstration's own object, the query density of every well-supported link scores the
    demonstrated link pose above nearly every random pose about the object."""
    from pipeline.features import compute_features
    from pipeline.hand import load_hand
    from pipeline.kinematics import HandKinematics, make_hand_plant
    from pipeline.query_density import QueryConfig, build_query_densities

    scenario, demo, learned, p, n = pinch
    rng = np.random.default_rng(1)
    features = compute_features(p, n, scenario.learning.features)
    query = build_query_densities(learned, features, rng, QueryConfig())  # the default 5000 kernels
    hand = load_hand()
    plant, model = make_hand_plant(hand)
    X = HandKinematics(plant, model, hand).links(
        pose_matrix(demo.point("h_g").X_WH)[None], demo.joints("h_g", hand)[None]
    )[0]
    checked = 0
    for name, Q in query.items():
        assert Q.n_kernels == QueryConfig().n_kernels
        if learned.contact_models[name].n_points_ < 100:
            continue  # a thinly supported model (a link barely touching) is noisy
        checked += 1
        Xl = X[hand.links.index(name)]
        at_demo = Q.score_samples(Xl[None, :3, 3], Rotation.from_matrix(Xl[None, :3, :3]).as_quat())[0]
        # Random poses about the object: mostly far from every kernel.
        p_r = rng.uniform(p.min(axis=0) - 0.03, p.max(axis=0) + 0.03, (2000, 3))
        q_r = Rotation.random(2000, random_state=rng).as_quat()
        random_scores = np.maximum(Q.score_samples(p_r, q_r), -50.0)
        assert np.isfinite(at_demo) and at_demo > np.percentile(random_scores, 99), name
    assert checked >= 3


def test_same_seed_same_grasps(handle):
    scenario, _, learned, p, n = handle
    a = plan(learned, p, n, scenario, np.random.default_rng(5))
    b = plan(learned, p, n, scenario, np.random.default_rng(5))
    assert np.array_equal(a.X_WH, b.X_WH) and np.array_equal(a.q, b.q) and np.array_equal(a.scores, b.scores)


def test_annealing_improves_and_clusters_rank_by_score(handle):
    """By score alone when the holdability ranking is off (test_grasps_hold checks that ranking)."""
    import dataclasses

    scenario, _, learned, p, n = handle
    hold = dataclasses.replace(scenario.planning.hold, rank=False)
    scenario = dataclasses.replace(scenario, planning=dataclasses.replace(scenario.planning, hold=hold))
    result = plan(learned, p, n, scenario, np.random.default_rng(2))
    assert np.all(np.diff(result.scores) <= 1e-12)  # best first
    reps = [c["representative"] for c in result.clusters]
    assert np.all(np.diff(result.scores[reps]) <= 1e-12)
    assert sum(len(c["members"]) for c in result.clusters) == len(result.scores)
    assert result.per_link.shape == (len(result.scores), len(result.links))
    # Joints stay within limits.
    from pipeline.hand import load_hand
    from pipeline.kinematics import HandKinematics, make_hand_plant

    hand = load_hand()
    plant, model = make_hand_plant(hand)
    kin = HandKinematics(plant, model, hand)
    assert np.all(result.q >= kin.lower - 1e-12) and np.all(result.q <= kin.upper + 1e-12)


def test_plan_cli_writes_ranked_clusters(tmp_path):
    import json
    import subprocess
    import sys

    out = tmp_path / "plan.json"
    r = subprocess.run(
        [sys.executable, "-m", "pipeline.cli", "plan", "--demo", "pinch_support-tablet_tube", "--object", "coke_bottle",
         "--scenario-text", SMALL, "--seed", "3", "--out", str(out)],
        capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    doc = json.loads(out.read_text())
    assert doc["schema"] == "grasp-transfer/plan/1" and doc["seed"] == 3
    clusters = doc["clusters"]
    assert [c["rank"] for c in clusters] == list(range(1, len(clusters) + 1)) and len(clusters[0]["joints"]) == 15
    # The assessed clusters by tier (hold and arrive clear; hold; arrive clear; the rest), each tier
    # best score first.
    assessed = [c for c in clusters if "holds" in c]
    holds = [c["holds"] and len(c["fingers_reaching"]) >= 2 for c in assessed]
    tier = [
        0 if h and c["arrives_clear"] else 1 if h else 2 if c["arrives_clear"] else 3
        for c, h in zip(assessed, holds, strict=True)
    ]
    assert tier == sorted(tier) and len(assessed) > 5
    for k in set(tier):
        group = [c["score"] for c, t in zip(assessed, tier, strict=True) if t == k]
        assert group == sorted(group, reverse=True)
    assert set(doc["timings_s"]) == {"features_s", "query_s", "optimise_s", "cluster_s", "hold_s"}
    bad = subprocess.run(
        [sys.executable, "-m", "pipeline.cli", "plan", "--model", str(tmp_path / "nope"), "--object", "mug_1",
         "--out", str(tmp_path / "p2.json")],
        capture_output=True, text=True,
    )  # fmt: skip
    assert bad.returncode == 2 and "not a learned model" in bad.stderr and not (tmp_path / "p2.json").exists()


def test_bench_reports_every_stage_and_the_ratio():
    """The benchmark itself runs from the command line on the full settings; here, tiny settings."""
    from pipeline.bench import run_benchmark

    tiny = "{planning: {optimise: {candidates: 20, initial_samples: 100, steps: 5}, query: {n_kernels: 500}}}"
    r = run_benchmark(load_scenario(text=tiny), repeats=1, naive_candidates=2, naive_steps=3)
    assert set(r) == {"features_s", "query_s", "optimise_1000_s", "cluster_s", "naive_over_vectorised", "settings"}
    assert r["settings"]["candidates"] == 20 and r["settings"]["kernels_per_link"] == 500
    assert all(r[k] > 0 for k in ("features_s", "query_s", "optimise_1000_s", "naive_over_vectorised"))


@pytest.fixture(scope="module")
def handle_problem(handle):
    from pipeline.features import compute_features
    from pipeline.plan import make_problem
    from pipeline.query_density import build_query_densities

    scenario, demo, learned, p, n = handle
    rng = np.random.default_rng(3)
    features = compute_features(p, n, scenario.learning.features)
    query = build_query_densities(learned, features, rng, scenario.planning.query)
    return make_problem(learned, features, query, scenario.planning, rng), demo


def test_fused_score_matches_the_densities_and_the_probes(handle_problem):
    """The compiled pass (kinematics, link densities, probe penetration) against the same terms
    computed one at a time: HandKinematics, PoseDensity.score_samples, the probes moved in numpy."""
    from pipeline.optimise import initialise, penetration

    problem, _ = handle_problem
    X_WH, q = initialise(problem, 400, np.random.default_rng(4))
    per_link, depth, below = problem.scorer(X_WH, problem.kin.full_joints(q), problem.config.table_z)
    X_WL = problem.kin.links(X_WH, q)
    for k, (name, i) in enumerate(zip(problem.links, problem.link_index, strict=True)):
        quat = Rotation.from_matrix(X_WL[:, i, :3, :3]).as_quat()
        ref = problem.query[name].score_samples(X_WL[:, i, :3, 3], quat)
        assert np.array_equal(np.isfinite(ref), np.isfinite(per_link[:, k])), name
        ok = np.isfinite(ref)
        assert np.allclose(per_link[ok, k], ref[ok], atol=1e-9), name
    ref_depth, ref_below = penetration(problem, X_WL)
    assert np.allclose(depth, ref_depth, atol=1e-12)
    assert np.allclose(below, ref_below, atol=1e-12)
    assert (depth > 0).mean() > 0.05  # initial samples often collide


@pytest.mark.parametrize("shares", [1, 2, 3, 7])
def test_the_fused_score_is_the_same_however_the_candidates_are_shared_out(handle_problem, shares, monkeypatch):
    """score_batch deals every thread every shares-th candidate and every link; whatever the count
    (here more shares than threads, and 401 candidates, which no count but 1 divides), each
    candidate's terms are the ones a single share computes, bit for bit."""
    import numba

    from pipeline.optimise import initialise

    problem, _ = handle_problem
    X_WH, q = initialise(problem, 401, np.random.default_rng(5))
    full = problem.kin.full_joints(q)
    monkeypatch.setattr(numba, "get_num_threads", lambda: 1)
    ref = problem.scorer(X_WH, full, problem.config.table_z)
    monkeypatch.setattr(numba, "get_num_threads", lambda: shares)
    got = problem.scorer(X_WH, full, problem.config.table_z)
    for a, b in zip(ref, got, strict=True):
        assert np.array_equal(a, b)


def test_the_compiled_proposal_is_the_numpy_one(handle_problem):
    """perturb (one compiled pass) against the same step written in numpy, from one Generator state:
    the wrist's normal step, its vMF turn in the world frame, the joints' step clamped."""
    from pipeline.density import sample_vmf
    from pipeline.optimise import initialise, perturb

    problem, _ = handle_problem
    cfg, kin = problem.config, problem.kin
    X_WH, q = initialise(problem, 300, np.random.default_rng(8))
    T = 0.4
    X, qq = perturb(X_WH, q, T, cfg, kin, np.random.default_rng(9))
    rng = np.random.default_rng(9)
    ref = X_WH.copy()
    ref[:, :3, 3] += cfg.step_p * T * rng.normal(size=(len(q), 3))
    turn = sample_vmf(np.tile([0.0, 0.0, 0.0, 1.0], (len(q), 1)), cfg.kappa_step / T**2, rng)
    ref[:, :3, :3] = Rotation.from_quat(turn).as_matrix() @ X_WH[:, :3, :3]
    ref_q = kin.clamp(q + cfg.step_joints * T * rng.normal(size=q.shape))
    np.testing.assert_allclose(X, ref, atol=1e-12)
    np.testing.assert_allclose(qq, ref_q, atol=1e-15)


def test_pruning_anneals_on_only_the_best(handle_problem):
    """optimise.prune: from its step on, only the kept fraction (the best by their score so far)
    anneals; the others are returned as they were. Without it every candidate moves."""
    import dataclasses

    from pipeline.optimise import anneal, initialise, score

    problem, _ = handle_problem
    X_WH, q = initialise(problem, 200, np.random.default_rng(11))
    s0, _ = score(problem, X_WH, q)
    pruned = dataclasses.replace(problem, config=dataclasses.replace(problem.config, prune=[[0.0, 0.1]]))
    X, qq, s, _ = anneal(pruned, X_WH, q, np.random.default_rng(12), steps=10)
    kept = np.argsort(-s0, kind="stable")[:20]
    rest = np.setdiff1d(np.arange(200), kept)
    assert (
        np.array_equal(s[rest], s0[rest]) and np.array_equal(X[rest], X_WH[rest]) and np.array_equal(qq[rest], q[rest])
    )
    assert (s[kept] > s0[kept]).sum() >= 10  # the kept ones do anneal
    _, _, s_all, _ = anneal(problem, X_WH, q, np.random.default_rng(12), steps=10)
    assert (s_all[rest] > s0[rest]).sum() >= 90


def test_object_signed_distance_is_outside_positive_inside_negative(handle_problem):
    from scipy.spatial import cKDTree

    problem, _ = handle_problem
    rng = np.random.default_rng(6)
    k = rng.choice(len(problem.p_WO), 300, replace=False)
    p, n = problem.p_WO[k], problem.n_WO[k]
    tree = cKDTree(problem.p_WO)
    # Outside, within a voxel's interpolation error; inside (the mug's walls are a few millimetres
    # thick, so only just inside), negative.
    for offset, sign in ((0.004, 1), (0.008, 1), (0.0015, -1)):
        pts = p + sign * offset * n
        d, _ = tree.query(pts)
        clear = d > 0.8 * offset  # still nearest to its own patch, not through a wall
        assert clear.sum() > 20
        sd = problem.scorer.signed_distance(pts[clear])
        if sign > 0:
            assert np.median(np.abs(sd - offset)) < 0.001, offset
        else:
            # (The mug's walls are 3 mm thick on a 2.5 mm grid: most, not all, read inside.)
            assert np.mean(sd < 0) > 0.85
    far = problem.p_WO.max(axis=0) + 0.2
    assert problem.scorer.signed_distance(far[None])[0] == np.inf


def test_block_minima_bound_the_signed_distance_everywhere_in_their_blocks(handle_problem):
    """The fused score skips a probe's eight reads where its block's minimum is at least its radius:
    that is exact only if no point of a block reads below the block's minimum."""
    problem, _ = handle_problem
    grid = problem.scorer.grid
    rng = np.random.default_rng(8)
    hi = grid.origin + grid.h * (grid.dims - 1)
    # Points all over the field, and points near the surface, where the values change sign.
    pts = np.vstack([rng.uniform(grid.origin, hi, (20000, 3)), problem.p_WO + rng.normal(0, 0.003, problem.p_WO.shape)])
    value = grid(pts)
    inside = np.isfinite(value)
    for block in (2, 4):
        minima, dims = grid.block_minima(block)
        assert minima.shape == (int(np.prod(dims)),)
        cell = np.floor((pts[inside] - grid.origin) / grid.h).astype(int) // block
        m = minima[(cell[:, 0] * dims[1] + cell[:, 1]) * dims[2] + cell[:, 2]]
        assert np.all(value[inside] >= m - 1e-12), block
        # And they are the blocks' own values, not a loose bound: some points come close to them.
        assert np.mean(value[inside] - m < grid.h) > 0.2
    assert (minima < 0).any() and (minima > 0).any()


def test_the_annealed_wrists_stay_within_the_arm_s_reach(pinch):
    """With the arm's reach in the score (reach_weight > 0) every annealed candidate's wrist centre is
    inside the LWR's shell, and within a few millimetres of the shell narrowed by the margin (the
    initial samples are drawn inside it; the reach is a penalty on the annealing's score, not a
    wall: measured on an AMD EPYC of family 26, one candidate ended 1.4 mm past the narrowed shell,
    none on the machines before); with reach_weight 0 (the default) the symmetric bottle gives
    grasps from its far side too, beyond the arm (measured: 32% of them)."""
    import dataclasses

    from pipeline.scene import arm_reach

    scenario, _, learned, p, n = pinch
    # The bottle 15 cm farther from the arm than it was demonstrated: its far side is beyond reach.
    p = p + np.array([0.15, 0.0, 0.0])
    reach = arm_reach("dlr_hit_2", "kuka_lwr4")
    cfg = dataclasses.replace(scenario.planning.optimise, reach_weight=2000.0)
    on = dataclasses.replace(scenario, planning=dataclasses.replace(scenario.planning, optimise=cfg))
    on = plan(learned, p, n, on, np.random.default_rng(3))
    assert reach.outside(on.X_WH).max() < 1e-9
    assert reach.outside(on.X_WH, cfg.reach_margin).max() < cfg.reach_margin / 4
    off_cfg = dataclasses.replace(cfg, reach_weight=0.0)
    off = dataclasses.replace(scenario, planning=dataclasses.replace(scenario.planning, optimise=off_cfg))
    off = plan(learned, p, n, off, np.random.default_rng(3))
    assert np.mean(reach.outside(off.X_WH) > 0) > 0.15


@pytest.mark.parametrize("points", [0, 3000])
def test_the_perceived_surface_of_a_thin_wall_ends_at_its_rim(points):
    """Tea cup 2's wall is 3 mm thick. The optimiser's signed distance (and the verification's
    perceived model built on it) from every point of the cloud the planner saw ends at the rim
    (1.0 mm above it); from 3000 of its points the nodes above the wall lie behind the inner wall's
    tangent planes, and the perceived rim stands 8.5 mm above the cup's."""
    from pipeline.features import compute_features
    from pipeline.plan import make_problem
    from pipeline.query_density import build_query_densities
    from pipeline.verify import perceived_parts

    scenario = load_scenario(text=SMALL)
    scenario.planning.optimise.collision_points = points
    learned = learn(load_demonstration("rim-water_glass"), scenario)
    cup = load_object("tea_cup_2")
    p, n = object_cloud(cup, np.eye(4), np.random.default_rng(0), spacing=scenario.planning.cloud_spacing)
    rim = p[:, 2].max()
    rng = np.random.default_rng(1)
    features = compute_features(p, n, scenario.learning.features)
    query = build_query_densities(learned, features, rng, scenario.planning.query)
    problem = make_problem(learned, features, query, scenario.planning, rng, cloud=(p, n))
    grid = problem.scorer.grid
    top = grid.inside_centres()[:, 2].max()
    cfg = scenario.planning.verify
    parts = perceived_parts(grid, p, False, cfg.parts, np.random.default_rng(2), n, cfg.bulge, cfg.max_parts)
    part_top = max(part.bounds[1][2] for part in parts)
    if points == 0:
        assert len(problem.p_WO) == len(p)
        assert top <= rim + 0.5 * grid.h, (top, rim)
        assert part_top <= rim + 0.0015, (part_top, rim)
    else:
        # The subsample's artefact, kept in view: what the default avoids.
        assert part_top > rim + 0.004, (part_top, rim)


@pytest.fixture(scope="module")
def allegro_power():
    """(scenario, learned, p, n): the Allegro's power grasp learned, and the YCB sugar box's cloud
    standing where the coke bottle stood."""
    import dataclasses

    from pipeline.plan import object_pose

    scenario = dataclasses.replace(load_scenario(text=SMALL), hand="allegro")
    demo = load_demonstration("power-coke_bottle", "allegro")
    learned = learn(demo, scenario)
    obj = load_object("package://drake_models/ycb/004_sugar_box.sdf", simulation=scenario.simulation)
    placed = dataclasses.replace(scenario.planning, object_xy=list(demo.object.xy), object_rest_pose=1)
    X_WO = object_pose(obj, placed)
    p, n = object_cloud(obj, X_WO, np.random.default_rng(0), spacing=scenario.planning.cloud_spacing)
    return scenario, learned, p, n


def test_finger_overlap_is_the_deepest_of_every_pair_of_fingers_probes(allegro_power):
    """The compiled finger-against-finger overlap against every pair of probe spheres on different
    fingers moved in numpy, at random joint values of the Allegro hand (whose thumb can reach into
    its index): equal wherever two fingers' probes overlap, and where it reads -inf (no two runs'
    bounding spheres meet) no pair overlaps."""
    from pipeline.kinematics import random_configurations
    from pipeline.optimise import TABLE_ONLY
    from pipeline.plan import hand_setup

    scenario, learned, p, n = allegro_power
    result = plan(learned, p, n, scenario, np.random.default_rng(1))
    problem = result.problem
    kin, probes = hand_setup("allegro")
    _, q = random_configurations(kin, 300, np.random.default_rng(2))
    got = problem.scorer.finger_overlap(kin.full_joints(q))
    finger_of = {link: f.name for f in kin.hand.fingers for link in f.links}
    X_WL = kin.links(np.tile(np.eye(4), (len(q), 1, 1)), q)
    centres, radii, fingers = [], [], []
    for i, (c, r) in enumerate(zip(probes.centres, probes.radii, strict=True)):
        keep = r != TABLE_ONLY
        if kin.hand.links[i] not in finger_of or not keep.any():
            continue
        centres.append(np.einsum("nij,kj->nki", X_WL[:, i, :3, :3], c[keep]) + X_WL[:, i, None, :3, 3])
        radii.append(r[keep])
        fingers += [finger_of[kin.hand.links[i]]] * int(keep.sum())
    c, r, f = np.concatenate(centres, axis=1), np.concatenate(radii), np.array(fingers)
    overlap = r[:, None] + r[None, :] - np.linalg.norm(c[:, :, None] - c[:, None, :], axis=-1)
    ref = np.where(f[:, None] != f[None, :], overlap, -np.inf).reshape(len(q), -1).max(axis=1)
    touching = ref > 0.0
    assert 0.05 < touching.mean() < 0.95
    np.testing.assert_allclose(got[touching], ref[touching], atol=1e-12)
    assert np.all(ref[np.isneginf(got)] <= 0.0)
    # The plan returns no candidate with fingers in each other, closed or as open as it arrives.
    tol = scenario.planning.optimise.finger_tolerance
    opening = learned.hand_model.h_t_ - learned.hand_model.h_g_
    for g in (0.0, 1.0):
        qq = kin.clamp(result.q + g * result.openings[:, None] * opening)
        assert problem.scorer.finger_overlap(kin.full_joints(qq)).max(initial=-np.inf) <= tol
    assert len(result.q) > 0
