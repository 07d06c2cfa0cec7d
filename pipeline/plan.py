"""Planning on a novel object: its cloud and features, query densities, optimisation, clusters.

plan() runs the paper's Sec. IV from a learned model and an object placed on the table, and times
each stage.
"""

import dataclasses
import time

import numpy as np

from pipeline.features import compute_features
from pipeline.optimise import LinkProbes, OptimiseConfig, Problem, cluster, optimise
from pipeline.query_density import QueryConfig, build_query_densities


@dataclasses.dataclass
class PlanConfig:
    # Spacing of the object's dense cloud (full models), metres.
    cloud_spacing: float = 0.0015
    # Query densities.
    query: QueryConfig = dataclasses.field(default_factory=QueryConfig)
    # Optimisation.
    optimise: OptimiseConfig = dataclasses.field(default_factory=OptimiseConfig)


@dataclasses.dataclass
class PlanResult:
    """Ranked grasp clusters: wrist poses X_WH (k, 4, 4), joints q (k, D), scores, per-link scores."""

    X_WH: np.ndarray
    q: np.ndarray
    scores: np.ndarray
    per_link: np.ndarray
    links: list
    clusters: list
    timings: dict


def plan(learned, points: np.ndarray, normals: np.ndarray, scenario, rng: np.random.Generator) -> PlanResult:
    """Plans grasps of a learned model on an object's cloud (points, normals in world, (m, 3))."""
    from pipeline.hand import load_hand
    from pipeline.kinematics import HandKinematics
    from pipeline.learn import _hand_geometry_plant
    from pipeline.link_surface import LinkSurfaces

    cfg = scenario.planning
    t = {}
    t0 = time.perf_counter()
    features = compute_features(points, normals, scenario.learning.features)
    t["features_s"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    query = build_query_densities(learned, features, rng, cfg.query)
    t["query_s"] = time.perf_counter() - t0
    hand = load_hand(learned.hand_id)
    plant, scene_graph, instance = _hand_geometry_plant(hand)
    kin = HandKinematics(plant, instance, hand)
    probes = LinkProbes(LinkSurfaces(plant, scene_graph, instance, hand.links))
    k = min(cfg.optimise.collision_points, len(features))
    sub = rng.choice(len(features), k, replace=False)
    problem = Problem(kin, learned.hand_model, query, probes, features.p[sub], features.n[sub], cfg.optimise)
    t0 = time.perf_counter()
    X, q, s, per_link = optimise(problem, rng)
    t["optimise_s"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    clusters = cluster(X, q, s)
    t["cluster_s"] = time.perf_counter() - t0
    return PlanResult(X, q, s, per_link, problem.links, clusters, t)
