"""Planning on a novel object: its cloud and features, query densities, optimisation, clusters.

plan() runs the paper's Sec. IV from a learned model and an object placed on the table, and times
each stage.
"""

import dataclasses
import dataclasses as dc
import functools
import time

import numpy as np

from pipeline.features import compute_features
from pipeline.grasp_quality import Holdability, HoldConfig, assess, tiers
from pipeline.grasp_quality import rank as rank_by_holding
from pipeline.hand import load_hand
from pipeline.kinematics import hand_geometry
from pipeline.optimise import LinkProbes, OptimiseConfig, Problem, arrival_openings, cluster, optimise
from pipeline.placement import place_on_table
from pipeline.query_density import QueryConfig, build_query_densities
from pipeline.scene import arm_reach, scenario_arm_id
from pipeline.verify import VerifyConfig


@dataclasses.dataclass
class PlanConfig:
    # Where the object stands on the table: x, y (m), a turn about the vertical (deg), and which of
    # its checked resting poses (0: the most probable).
    object_xy: list[float] = dataclasses.field(default_factory=lambda: [0.1, 0.0])
    object_yaw_deg: float = 0.0
    object_rest_pose: int = 0
    # Spacing of the object's dense cloud (full models), metres.
    cloud_spacing: float = 0.0015
    # Query densities.
    query: QueryConfig = dataclasses.field(default_factory=QueryConfig)
    # Optimisation.
    optimise: OptimiseConfig = dataclasses.field(default_factory=OptimiseConfig)
    # Ranking the clusters by whether they can hold (pipeline.grasp_quality).
    hold: HoldConfig = dataclasses.field(default_factory=HoldConfig)
    # Simulating the best feasible candidates on the perceived object before executing one
    # (pipeline.verify).
    verify: VerifyConfig = dataclasses.field(default_factory=VerifyConfig)


@dataclasses.dataclass
class PlanResult:
    """Ranked grasp clusters: wrist poses X_WH (k, 4, 4), joints q (k, D), scores, per-link scores, and
    the fraction of the demonstrated opening each candidate's hand arrives with (k,)."""

    X_WH: np.ndarray
    q: np.ndarray
    scores: np.ndarray
    per_link: np.ndarray
    links: list
    clusters: list
    timings: dict
    # What the search ran on: the object's SurfaceFeatures and {link: query PoseDensity}.
    features: object = None
    query: dict | None = None
    openings: np.ndarray | None = None
    # Whether each candidate's hand arrives clear of the object at its opening (k,).
    clear: np.ndarray | None = None
    # The holdability of the assessed cluster representatives (pipeline.grasp_quality.Holdability),
    # in the order of `clusters`' first entries; None when not assessed.
    holdability: object = None
    # The optimisation problem (its scorer holds the perceived surface).
    problem: object = None

    def candidates(self) -> list[tuple]:
        """The clusters' representatives as the refinement walks them: [(X_WH, q, opening), ...]."""
        reps = [c["representative"] for c in self.clusters]
        return [(self.X_WH[i], self.q[i], self.openings[i]) for i in reps]

    @property
    def grid(self):
        """The perceived surface the plan ran on (the optimiser's SignedDistanceGrid)."""
        return self.problem.scorer.grid


@functools.lru_cache(maxsize=4)
def hand_setup(hand_id: str) -> tuple:
    """Returns (HandKinematics, LinkProbes) of a hand, read from its plant once per process."""
    geometry = hand_geometry(hand_id)
    return geometry.kinematics, LinkProbes(geometry.surfaces)


def make_problem(
    learned, features, query: dict, config: PlanConfig, rng: np.random.Generator, surface: tuple | None = None,
    reach=None, cloud: tuple | None = None,
) -> Problem:  # fmt: skip
    """Returns the optimisation problem of a learned model on an object's features (world), given its
    query densities: the hand's kinematics and probes, and the object's points for collision.
    surface: (p_WO (m, 3), n_WO (m, 3), SignedDistanceGrid) of an earlier problem on the same
    features (problem_surface), shared instead of drawn and computed again. reach: the arm's
    (pipeline.scene.ArmReach, see arm_reach_of), None for a hand with no arm. cloud: (points,
    normals) (m, 3) each, the cloud the features were computed from: with
    config.optimise.collision_points 0 the collision points are all of it (None: the features')."""
    kin, probes = hand_setup(learned.hand_id)
    if surface is None:
        k = config.optimise.collision_points
        if k > 0:
            sub = np.sort(rng.choice(len(features), min(k, len(features)), replace=False))
            p_WO, n_WO = features.p[sub], features.n[sub]
        elif cloud is not None:
            p_WO, n_WO = (np.asarray(a, float) for a in cloud)
        else:
            p_WO, n_WO = features.p, features.n
        grid = None
    else:
        p_WO, n_WO, grid = surface
    X_gt = np.linalg.inv(learned.X_WH_g) @ learned.X_WH_t
    opening = learned.hand_model.h_t_ - learned.hand_model.h_g_
    return Problem(
        kin, learned.hand_model, query, probes, p_WO, n_WO, config.optimise, (X_gt, opening), grid, reach
    )  # fmt: skip


def arm_reach_of(scenario):
    """The ArmReach of the scenario's hand on its arm (pipeline.scene.arm_reach), or None when the
    hand names no arm or the optimiser leaves the reach out (reach_weight 0: no plant to read)."""
    if scenario.planning.optimise.reach_weight <= 0:
        return None
    arm = scenario_arm_id(scenario, load_hand(scenario.hand))
    return arm_reach(scenario.hand, arm) if arm else None


def problem_surface(problem: Problem) -> tuple:
    """(p_WO, n_WO, SignedDistanceGrid): a problem's collision points and their signed distance, for
    make_problem(surface=) on the same features."""
    return problem.p_WO, problem.n_WO, problem.scorer.grid


def plan(
    learned, points: np.ndarray, normals: np.ndarray, scenario, rng: np.random.Generator, progress=None,
    features=None, surface=None,
):  # fmt: skip
    """Plans grasps of a learned model on an object's cloud (points, normals in world, (m, 3));
    returns a PlanResult. progress: a pipeline.progress.ProgressBar (or None) for the long stages.
    features: the cloud's SurfaceFeatures when already computed, and surface its collision points
    and signed distance (problem_surface of an earlier plan on them): a library's plans share them."""
    cfg = scenario.planning
    t = {}
    t0 = time.perf_counter()
    if features is None:
        features = compute_features(points, normals, scenario.learning.features)
    t["features_s"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    query = build_query_densities(learned, features, rng, cfg.query, progress)
    t["query_s"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    problem = make_problem(learned, features, query, cfg, rng, surface, arm_reach_of(scenario), (points, normals))
    X, q, s, per_link = optimise(problem, rng, progress)
    # No candidate with a link below the table, closed or as open as it arrives.
    openings, clear = arrival_openings(problem, X, q)
    keep = np.isfinite(openings)
    X, q, s, per_link, openings, clear = X[keep], q[keep], s[keep], per_link[keep], openings[keep], clear[keep]
    t["optimise_s"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    clusters = cluster(X, q, s)
    t["cluster_s"] = time.perf_counter() - t0
    holdability = None
    if cfg.hold.candidates > 0 and clusters:
        # The clusters that can hold first (each group in score order), then the rest.
        t0 = time.perf_counter()
        fingers = grip_fingers(learned, problem.kin.hand)
        reach = min(2, len(fingers))
        reps = np.array([c["representative"] for c in clusters])
        holdability = assess_clusters(problem, X[reps], q[reps], openings[reps], clear[reps], fingers, cfg.hold)
        k = len(holdability.holds)
        head, tail = clusters[:k], clusters[k:]
        reps = reps[:k]
        order = rank_by_holding(s[reps], holdability, reach, clear[reps]) if cfg.hold.rank else np.arange(k)
        clusters = [head[i] for i in order] + tail
        holdability = _reordered(holdability, order)
        t["hold_s"] = time.perf_counter() - t0
    return PlanResult(
        X, q, s, per_link, problem.links, clusters, t, features, query, openings, clear, holdability, problem
    )


def grip_fingers(learned, hand) -> list[str]:
    """The fingers that close and squeeze in a grasp of this model: the demonstration's grip fingers
    (every finger of the hand's closing section when it names none)."""
    named = [f for f in learned.grip_fingers if f in hand.closing.fingers]
    return named or list(hand.closing.fingers)


def assess_clusters(problem, X_WH, q, openings, clear, fingers: list[str], config: HoldConfig) -> Holdability:
    """The Holdability (pipeline.grasp_quality.assess) of the first k of n cluster representatives
    X_WH (n, 4, 4), q (n, D), best scored first, with their arrival openings and whether they arrive
    clear ((n,) each): config.candidates of them, and when none of those holds and arrives clear
    (tier 0), every one up to config.max_candidates (assessed config.candidates at a time)."""
    reach = min(2, len(fingers))
    cap = min(len(q), max(config.candidates, config.max_candidates))
    k = min(config.candidates, cap)
    h = assess(problem, X_WH[:k], q[:k], fingers, config, openings[:k])
    # All of them, not up to the first batch with a tier-0 one: the ranking then holds every tier-0
    # cluster first, and verification and replanning get the lower ones when the best fails
    # (experiment 1's novel trials: the first 30 only 40/63, on to the first such batch 41, all 44).
    if (tiers(h, reach, clear[:k]) == 0).any():
        return h
    while k < cap:
        m = min(k + config.candidates, cap)
        more = assess(problem, X_WH[k:m], q[k:m], fingers, config, openings[k:m])
        h = dc.replace(
            h,
            contacts=h.contacts + more.contacts,
            reached=h.reached + more.reached,
            capacity=np.concatenate([h.capacity, more.capacity]),
            holds=np.concatenate([h.holds, more.holds]),
        )
        k = m
    return h


def _reordered(h, order):
    return dc.replace(
        h,
        contacts=[h.contacts[i] for i in order],
        reached=[h.reached[i] for i in order],
        capacity=h.capacity[order],
        holds=h.holds[order],
    )


PLAN_SCHEMA = "grasp-transfer/plan/1"


def object_pose(model, config: PlanConfig) -> np.ndarray:
    """Returns X_WO (4, 4): the object in its chosen resting pose, centred at object_xy, turned by yaw."""
    return place_on_table(model, config.object_rest_pose, config.object_xy, config.object_yaw_deg, what="plan")[1]


def to_json(result: PlanResult, hand, meta: dict, top: int | None = None) -> dict:
    """Returns the plan.json document: the ranked clusters' representatives (schema PLAN_SCHEMA)."""
    clusters = []
    h = result.holdability
    for rank, c in enumerate(result.clusters[:top] if top else result.clusters, start=1):
        i = c["representative"]
        entry = {
            "rank": rank,
            "score": float(result.scores[i]),
            "members": len(c["members"]),
            "X_WH": np.round(result.X_WH[i], 9).tolist(),
            "joints": {n: float(v) for n, v in zip(hand.actuated_joints, result.q[i], strict=True)},
            "arrival_opening": float(result.openings[i]) if result.openings is not None else None,
            "arrives_clear": bool(result.clear[i]) if result.clear is not None else None,
            "link_log_density": {n: float(v) for n, v in zip(result.links, result.per_link[i], strict=True)},
        }
        if h is not None and rank <= len(h.holds):
            # The planner's prediction (pipeline.grasp_quality), which ranks the clusters that hold first.
            entry.update(
                holds=bool(h.holds[rank - 1]),
                hold_margin=round(float(h.margin[rank - 1]), 3),
                fingers_reaching=list(h.reached[rank - 1]),
            )
        clusters.append(entry)
    return {
        "schema": PLAN_SCHEMA,
        **meta,
        "timings_s": {k: round(v, 4) for k, v in result.timings.items()},
        "clusters": clusters,
    }
