"""`grasp-transfer bench`: times the transfer stages on a reference demonstration and object.

Stages: surface features, query densities, the optimisation that produces the scenario's candidates
(every one annealed to the end of its schedule), clustering; and the same annealing with a
straightforward per-candidate loop over Drake's own kinematics on a subset of candidates, scaled per
candidate-step, as a ratio. Medians of a few repeats; the settings are the scenario's, as the
evaluation uses them.
"""

import time

import numpy as np
from pydrake.math import RigidTransform
from scipy.spatial.transform import Rotation

from pipeline.demonstration import load_demonstration
from pipeline.features import compute_features
from pipeline.kinematics import make_hand_plant
from pipeline.learn import learn
from pipeline.library import learn_library, plan_library
from pipeline.objects import load_object, object_cloud
from pipeline.optimise import anneal, cluster, initialise, optimise, perturb
from pipeline.plan import arm_reach_of, hand_setup, make_problem, object_pose
from pipeline.query_density import build_query_densities
from pipeline.refine import refine
from pipeline.workcell import Workcell

REFERENCE_DEMO = "rim-water_glass"
REFERENCE_OBJECT = "tea_cup_1"


def _naive_seconds_per_candidate_step(problem, learned, X_WH, q, steps: int) -> float:
    """Seconds per candidate-step of annealing written as a plain loop: one candidate at a time,
    link poses from Drake's CalcRelativeTransform, one density evaluation per link."""
    hand = problem.kin.hand
    plant, model = make_hand_plant(hand)
    context = plant.CreateDefaultContext()
    base = plant.GetBodyByName(hand.base_link, model)
    joints = {
        n: plant.GetJointByName(n, model) for n in [*hand.actuated_joints, *(c.joint for c in hand.coupled_joints)]
    }
    frames = [plant.GetBodyByName(n, model).body_frame() for n in problem.links]
    rng = np.random.default_rng(0)
    cfg = problem.config

    def one_score(X, qq):
        plant.SetFreeBodyPose(context, base, RigidTransform(X))
        for name, value in hand.joint_values(qq).items():
            joints[name].set_angle(context, value)
        total = float(problem.hand_model.score_samples(qq[None])[0])
        for name, frame in zip(problem.links, frames, strict=True):
            X_WL = plant.CalcRelativeTransform(context, plant.world_frame(), frame)
            quat = Rotation.from_matrix(X_WL.rotation().matrix()).as_quat()
            s = problem.query[name].score_samples(X_WL.translation()[None], quat[None])[0]
            total += max(s, cfg.log_floor)
        return total

    t0 = time.perf_counter()
    for i in range(len(q)):
        cur_X, cur_q = X_WH[i : i + 1], q[i : i + 1]
        cur = one_score(cur_X[0], cur_q[0])
        for k in range(steps):
            T = cfg.t_start + (cfg.t_end - cfg.t_start) * k / max(steps - 1, 1)
            new_X, new_q = perturb(cur_X, cur_q, T, cfg, problem.kin, rng)
            new = one_score(new_X[0], new_q[0])
            if new >= cur or rng.random() < np.exp((new - cur) / (cfg.accept_scale * T)):
                cur_X, cur_q, cur = new_X, new_q, new
    return (time.perf_counter() - t0) / (len(q) * steps)


def run_benchmark(scenario, repeats: int = 3, naive_candidates: int = 10, naive_steps: int = 20) -> dict:
    """Returns the benchmark's figures (see the module docstring) as a dict."""
    learned = learn(load_demonstration(REFERENCE_DEMO), scenario)
    obj = load_object(REFERENCE_OBJECT)
    cfg = scenario.planning
    X_WO = object_pose(obj, cfg)
    times = {"features_s": [], "query_s": [], "optimise_s": [], "cluster_s": []}
    for r in range(repeats):
        rng = np.random.default_rng(r)
        p, n = object_cloud(obj, X_WO, rng, spacing=cfg.cloud_spacing)
        t0 = time.perf_counter()
        features = compute_features(p, n, scenario.learning.features)
        times["features_s"].append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        query = build_query_densities(learned, features, rng, cfg.query)
        times["query_s"].append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        # As plan() makes it (the arm's reach too, where the scenario's optimiser weighs it).
        problem = make_problem(learned, features, query, cfg, rng, reach=arm_reach_of(scenario), cloud=(p, n))
        X, q, s, _ = optimise(problem, rng)
        times["optimise_s"].append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        cluster(X, q, s)
        times["cluster_s"].append(time.perf_counter() - t0)
    # Side by side: the batched annealing and the per-candidate loop on the same start.
    rng = np.random.default_rng(100)
    X0, q0 = initialise(problem, naive_candidates, rng)
    t0 = time.perf_counter()
    anneal(problem, X0, q0, rng, steps=naive_steps)
    batched_small = (time.perf_counter() - t0) / (naive_candidates * naive_steps)
    naive = _naive_seconds_per_candidate_step(problem, learned, X0, q0, naive_steps)
    opt = cfg.optimise
    optimise_s = float(np.median(times["optimise_s"]))
    batched_per_step = optimise_s / (opt.candidates * opt.steps)
    return {
        "features_s": float(np.median(times["features_s"])),
        "query_s": float(np.median(times["query_s"])),
        "optimise_1000_s": optimise_s * 1000 / opt.candidates,
        "cluster_s": float(np.median(times["cluster_s"])),
        "naive_over_vectorised": naive / batched_per_step,
        "settings": {
            "demo": REFERENCE_DEMO,
            "object": REFERENCE_OBJECT,
            "candidates": opt.candidates,
            "initial_samples": opt.initial_samples,
            "steps": opt.steps,
            "kernels_per_link": cfg.query.n_kernels,
            "links": len(problem.links),
            "repeats": repeats,
            "naive_candidates": naive_candidates,
            "naive_steps": naive_steps,
            "naive_s_per_candidate_step": naive,
            "batched_s_per_candidate_step": batched_per_step,
            "batched_small_batch_s_per_candidate_step": batched_small,
        },
    }


LIBRARY_OBJECTS = ("tea_cup_1", "coke_bottle", "herring_tin")


def run_library_benchmark(scenario, objects=LIBRARY_OBJECTS, seed: int = 0) -> dict:
    """Times planning with the scenario's hand's whole library (pipeline.library) on each object of
    `objects`, standing as the planner's default places it: the library's plans (shared features,
    each demonstration's query densities, optimisation, clustering and holding assessment) and the
    refinement down the merged ranking to the first feasible grasp. Returns {"library_s": median
    seconds per object, refinement included; "library_per_demo_s": {demonstration: median seconds
    of its plan}; "library_objects": {object: {"plan_s", "refine_s", "chosen"}}}."""
    models = learn_library(scenario.hand, scenario)
    kin, _ = hand_setup(scenario.hand)
    per_object, per_demo = {}, {m.demo.name: [] for m in models}
    for object_id in objects:
        model = load_object(object_id)
        X_WO = object_pose(model, scenario.planning)
        rng = np.random.default_rng(seed)
        p, n = object_cloud(model, X_WO, rng, spacing=scenario.planning.cloud_spacing)
        t0 = time.perf_counter()
        result = plan_library(models, p, n, scenario, rng)
        plan_s = time.perf_counter() - t0
        for name in per_demo:
            per_demo[name].append(result.timings[f"plan_s/{name}"])
        workcell = Workcell(scenario, str(model.sdf_path), X_WO)
        t0 = time.perf_counter()
        refined = refine(workcell, result.candidates(), models[0].demo, kin, scenario.refine, scenario.motion, rng)
        refine_s = time.perf_counter() - t0
        chosen = None if refined.plan is None else result.ranking[refined.cluster].demo
        per_object[object_id] = {"plan_s": plan_s, "refine_s": refine_s, "chosen": chosen}
    return {
        "library_s": float(np.median([v["plan_s"] + v["refine_s"] for v in per_object.values()])),
        "library_per_demo_s": {k: float(np.median(v)) for k, v in per_demo.items()},
        "library_objects": per_object,
        "library_hand": scenario.hand,
    }
