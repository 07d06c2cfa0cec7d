"""Transfer (Sec. IV): query densities, the batched annealing on Eq. 19, clusters."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from pipeline.demonstration import _pose_matrix, load_demonstration
from pipeline.learn import learn
from pipeline.objects import load_object, object_cloud
from pipeline.plan import plan
from pipeline.scenario import load_scenario

SMALL = "{planning: {optimise: {candidates: 60, initial_samples: 600, steps: 40}, query: {n_kernels: 2000}}}"


@pytest.fixture(scope="module")
def handle():
    scenario = load_scenario(text=SMALL)
    demo = load_demonstration("handle-mug_1")
    learned = learn(demo, scenario)
    obj = load_object("mug_1")
    X_WO = _pose_matrix(demo.point("h_g").X_WO)
    p, n = object_cloud(obj, X_WO, np.random.default_rng(0), spacing=scenario.planning.cloud_spacing)
    return scenario, demo, learned, p, n


def test_query_density_scores_the_demonstrated_link_pose_high(handle):
    from pipeline.features import compute_features
    from pipeline.hand import load_hand
    from pipeline.kinematics import HandKinematics, make_hand_plant
    from pipeline.query_density import QueryConfig, build_query_densities

    scenario, demo, learned, p, n = handle
    rng = np.random.default_rng(1)
    features = compute_features(p, n, scenario.learning.features)
    query = build_query_densities(learned, features, rng, QueryConfig())  # the default 5000 kernels
    hand = load_hand()
    plant, model = make_hand_plant(hand)
    X = HandKinematics(plant, model, hand).links(
        _pose_matrix(demo.point("h_g").X_WH)[None], demo.joints("h_g", hand)[None]
    )[0]
    checked = 0
    for name, Q in query.items():
        assert Q.n_kernels == QueryConfig().n_kernels
        if learned.contact_models[name].n_points_ < 100:
            continue  # a thinly supported model (a thumb link touching a 1 cm handle bar) is noisy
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
    scenario, _, learned, p, n = handle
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
    scores = [c["score"] for c in doc["clusters"]]
    assert scores == sorted(scores, reverse=True) and len(doc["clusters"][0]["joints"]) == 15
    assert set(doc["timings_s"]) == {"features_s", "query_s", "optimise_s", "cluster_s"}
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
