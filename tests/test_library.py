"""Planning with a hand's whole library (--demo auto): the library, the normalised score, the merged
ranking the refinement walks, and the command line."""

import json

import numpy as np
import pytest
import yaml

from pipeline.cli import main
from pipeline.demonstration import demo_dir
from pipeline.errors import UserError
from pipeline.library import learn_library, library_demos, plan_library
from pipeline.objects import load_object
from pipeline.plan import object_pose
from pipeline.scenario import load_scenario
from pipeline.sensing import perceive


def _scenario(candidates: int = 150):
    # Fewer annealed candidates than the default 1000: these tests check the library's bookkeeping,
    # not the quality of its grasps (the physics test below and the success tables do that).
    scenario = load_scenario()
    scenario.planning.optimise = scenario.planning.optimise.with_candidates(candidates)
    return scenario


def _cloud(object_id, scenario, seed=0):
    model = load_object(object_id)
    rng = np.random.default_rng(seed)
    p, n = perceive(model, object_pose(model, scenario.planning), rng, False, scenario.sensing, 0.0015)
    return p, n, rng


@pytest.mark.parametrize("hand_id", ["dlr_hit_2", "dlr_hand_2", "allegro"])
def test_the_library_is_the_hands_default_demonstration_of_each_grasp_type(hand_id):
    defaults = yaml.safe_load((demo_dir(hand_id) / "defaults.yaml").read_text())
    assert library_demos(hand_id) == list(dict.fromkeys(defaults.values()))


def test_a_hand_without_a_library_is_a_clear_error(monkeypatch, tmp_path):
    import pipeline.library as library

    monkeypatch.setattr(library, "demo_dir", lambda hand_id: tmp_path)
    with pytest.raises(UserError, match="no demonstration library"):
        library_demos("dlr_hit_2")


@pytest.fixture(scope="module")
def small_library():
    """Two types of dlr_hit_2's library (a rim pinch of 2 links, a handle grasp of 1)."""
    scenario = _scenario()
    models = [m for m in learn_library("dlr_hit_2", scenario) if m.demo.name in ("rim-water_glass", "handle-mug_1")]
    return scenario, models


def test_the_reference_is_the_demonstrated_grasp_on_its_own_object_and_is_reproducible(small_library):
    from pipeline.library import reference_score

    scenario, models = small_library
    for m in models:
        assert np.isfinite(m.reference) and m.factors == len(m.learned.contact_models) + 1
        # Computed again from scratch (the cached value removed): the same number.
        m.learned.meta.pop("reference_score")
        assert reference_score(m.learned, m.demo, scenario) == pytest.approx(m.reference, abs=1e-9)


def test_the_merged_ranking_is_by_tier_then_normalised_score_and_carries_each_grasps_demonstration(small_library):
    scenario, models = small_library
    p, n, rng = _cloud("tea_cup_1", scenario)
    lp = plan_library(models, p, n, scenario, rng)
    assert {g.demo for g in lp.ranking} == {m.demo.name for m in models}
    by_name = {m.demo.name: m for m in models}
    for g in lp.ranking:
        m = by_name[g.demo]
        r = lp.results[g.demo]
        i = r.clusters[g.cluster]["representative"]
        # The normalisation stated in pipeline.library: per factor, against the demonstration itself.
        assert g.normalised == pytest.approx((r.scores[i] - m.reference) / m.factors)
        np.testing.assert_array_equal(g.X_WH, r.X_WH[i])
    keys = [(g.tier, -g.normalised) for g in lp.ranking]
    assert keys == sorted(keys)
    # The refinement's candidates: each with its own demonstration, in the ranking's order.
    for (_, q, opening, demo), g in zip(lp.candidates(), lp.ranking, strict=True):
        assert demo.name == g.demo and opening == g.opening
        np.testing.assert_array_equal(q, g.q)
    lines = lp.explain()
    assert len(lines) == len(models) + 1 and lines[-1].strip().startswith("chosen: " + lp.ranking[0].demo)
    # One cloud, one hand: every plan checks collisions against the same points and signed distance.
    grids = {id(r.problem.scorer.grid) for r in lp.results.values()}
    assert len(grids) == 1


def test_auto_is_deterministic_for_a_seed(small_library):
    scenario, models = small_library
    runs = []
    for _ in range(2):
        p, n, rng = _cloud("tea_cup_2", scenario, seed=7)
        lp = plan_library(models, p, n, scenario, rng)
        runs.append([(g.demo, g.cluster, round(g.normalised, 9)) for g in lp.ranking[:20]])
    assert runs[0] == runs[1]


def test_the_normalised_score_does_not_favour_the_model_with_fewer_links(small_library):
    """On the water glass, the rim pinch demonstrated on it (2 links) ranks above the handle grasp
    (1 link), whose raw score a single factor would favour less: by construction the raw product
    of Eq. 19 is not comparable, the normalised score is."""
    scenario, models = small_library
    p, n, rng = _cloud("water_glass", scenario)
    lp = plan_library(models, p, n, scenario, rng)
    best = lp.best_by_type()
    assert best["rim-water_glass"].normalised > best["handle-mug_1"].normalised
    assert lp.ranking[0].demo == "rim-water_glass"


def test_refinement_walks_down_the_merged_ranking_across_types():
    """The first candidate infeasible (a top grasp's wrist far out of the arm's reach): the
    refinement goes on to the next one, the rim pinch demonstrated on the glass, and plans it."""
    from pipeline.demonstration import load_demonstration, place_frames
    from pipeline.plan import hand_setup
    from pipeline.refine import refine
    from pipeline.workcell import Workcell

    scenario = load_scenario()
    kin, _ = hand_setup("dlr_hit_2")
    rim, top = load_demonstration("rim-water_glass"), load_demonstration("top-mug_1")
    from pipeline.poses import pose_matrix

    X_far = pose_matrix(top.point("h_g").X_WH).copy()
    X_far[:3, 3] += [3.0, 0.0, 0.0]
    X_rim = pose_matrix(rim.point("h_g").X_WH)
    candidates = [
        (X_far, top.joints("h_g", kin.hand), 1.0, top),
        (X_rim, rim.joints("h_g", kin.hand), 1.0, rim),
    ]
    model = load_object("water_glass")
    _, X_WO = place_frames(rim, model)
    workcell = Workcell(scenario, str(model.sdf_path), X_WO)
    refined = refine(workcell, candidates, top, kin, scenario.refine, scenario.motion, np.random.default_rng(0))
    assert refined.rejected and refined.rejected[0][0] == 0 and refined.rejected[0][1].startswith("unreachable")
    assert refined.cluster == 1 and refined.plan is not None
    # The candidate's own demonstration gives its approach, whatever the default one is.
    again = refine(workcell, candidates, rim, kin, scenario.refine, scenario.motion, np.random.default_rng(0))
    assert again.cluster == 1
    for a, b in zip(again.plan.knots, refined.plan.knots, strict=True):
        np.testing.assert_allclose(np.concatenate([a[1], a[2]]), np.concatenate([b[1], b[2]]))


@pytest.mark.slow
def test_plan_without_a_demonstration_plans_with_the_whole_library(tmp_path, capsys):
    out = tmp_path / "plan.json"
    assert main(["plan", "--object", "tea_cup_1", "--candidates", "150", "--out", str(out)]) == 0
    doc = json.loads(out.read_text())
    names = library_demos("dlr_hit_2")
    assert doc["demo"] == "auto" and set(doc["types"]) == set(names)
    assert all(c["demo"] in names and c["grasp_type"] for c in doc["clusters"])
    assert [c["rank"] for c in doc["clusters"]] == list(range(1, len(doc["clusters"]) + 1))
    printed = capsys.readouterr().out
    assert "chosen:" in printed and all(name in printed for name in names)


def test_a_protocol_takes_auto_as_its_only_demonstration(capsys):
    assert main(["evaluate", "--protocol", "experiment1", "--demo", "rim-water_glass"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "auto" in err


# Experiment 1's training objects, each placed as the protocol's row of its demonstration places it
# (hand, that demonstration, the object); the library is the hand's defaults, which need not include
# the row's demonstration (rim-mug_2, handle-mug_2 are not defaults).
TRAINING_ROWS = [
    ("dlr_hit_2", "pinch_support-tablet_tube", "tablet_tube"),
    ("dlr_hit_2", "pinch-coke_bottle", "coke_bottle"),
    ("dlr_hit_2", "power-dumpling_box", "dumpling_box"),
    ("dlr_hit_2", "rim-water_glass", "water_glass"),
    ("dlr_hit_2", "rim-mug_2", "mug_2"),
    ("dlr_hand_2", "handle-mug_1", "mug_1"),
    ("dlr_hand_2", "handle-mug_2", "mug_2"),
    ("dlr_hand_2", "pinch_support-coke_bottle", "coke_bottle"),
]


def test_the_training_rows_are_experiment_ones():
    from pipeline.evaluate import load_protocol

    rows = {(h, d) for d, _, h in load_protocol("experiment1").pairs}
    assert {(h, d) for h, d, _ in TRAINING_ROWS} <= rows
    from pipeline.demonstration import load_demonstration

    assert all(load_demonstration(d, h).object.id == o for h, d, o in TRAINING_ROWS)


@pytest.mark.slow
@pytest.mark.parametrize(("hand_id", "row_demo", "object_id"), TRAINING_ROWS)
def test_auto_lifts_every_training_object_of_experiment_one(hand_id, row_demo, object_id):
    """Physics: with the whole library, on the object in its demonstrated resting pose (seed 0), the
    type auto chooses lifts it 20 cm and holds it."""
    from pipeline.evaluate import run_trials

    scenario = load_scenario()
    (trial,) = run_trials(scenario, [(row_demo, [object_id], hand_id)], 1, ("transfer",), library=True)
    assert trial.split == "training" and trial.chosen_demo in library_demos(hand_id)
    assert trial.success, (trial.chosen_demo, trial.failure_mode, trial.choice)


def test_each_type_of_the_library_gets_the_refinements_whole_budget():
    """More infeasible candidates of the best type than max_candidates: the refinement still reaches
    the next type's grasp."""
    from pipeline.demonstration import load_demonstration, place_frames
    from pipeline.plan import hand_setup
    from pipeline.poses import pose_matrix
    from pipeline.refine import refine
    from pipeline.workcell import Workcell

    scenario = load_scenario()
    scenario.refine.max_candidates = 3
    kin, _ = hand_setup("dlr_hit_2")
    rim, top = load_demonstration("rim-water_glass"), load_demonstration("top-mug_1")
    # The top grasp sunk 10 cm into the table: within the arm's reach, infeasible.
    X_low = pose_matrix(top.point("h_g").X_WH).copy()
    X_low[:3, 3] += [0.0, 0.0, -0.10]
    low = (X_low, top.joints("h_g", kin.hand), 1.0, top)
    candidates = [low] * 5 + [(pose_matrix(rim.point("h_g").X_WH), rim.joints("h_g", kin.hand), 1.0, rim)]
    model = load_object("water_glass")
    workcell = Workcell(scenario, str(model.sdf_path), place_frames(rim, model)[1])
    refined = refine(workcell, candidates, top, kin, scenario.refine, scenario.motion, np.random.default_rng(0))
    # Three of the top grasps tried (its budget), the other two skipped, then the rim grasp.
    assert [k for k, _ in refined.rejected] == [0, 1, 2] and refined.cluster == 5
    assert all(r.startswith("collision") for _, r in refined.rejected), refined.rejected


def test_candidates_beyond_the_arm_s_reach_are_refused_first_and_do_not_use_up_the_budget():
    """A wrist the arm cannot put where it must (3 m off) is refused before any other check, and
    such candidates, however many, leave the refinement's budget to the ones it can reach."""
    from pipeline.demonstration import load_demonstration, place_frames
    from pipeline.plan import hand_setup
    from pipeline.poses import pose_matrix
    from pipeline.refine import refine
    from pipeline.workcell import Workcell

    scenario = load_scenario()
    scenario.refine.max_candidates = 3
    kin, _ = hand_setup("dlr_hit_2")
    rim = load_demonstration("rim-water_glass")
    X_far = pose_matrix(rim.point("h_g").X_WH).copy()
    X_far[:3, 3] += [3.0, 0.0, 0.0]
    far = (X_far, rim.joints("h_g", kin.hand), 1.0)
    candidates = [far] * 5 + [(pose_matrix(rim.point("h_g").X_WH), rim.joints("h_g", kin.hand), 1.0)]
    model = load_object("water_glass")
    workcell = Workcell(scenario, str(model.sdf_path), place_frames(rim, model)[1])
    assert workcell.reach.outside(X_far[None])[0] > 2.0
    refined = refine(workcell, candidates, rim, kin, scenario.refine, scenario.motion, np.random.default_rng(0))
    assert refined.rejected == [(k, "unreachable (out of the arm's reach)") for k in range(5)]
    assert refined.cluster == 5 and refined.plan is not None
    scenario.refine.reach_tolerance = None  # every candidate tried: the budget runs out on the far ones
    refined = refine(workcell, candidates, rim, kin, scenario.refine, scenario.motion, np.random.default_rng(0))
    assert refined.cluster is None and [r for _, r in refined.rejected] == ["unreachable"] * 3
