"""Planning with a hand's whole library of grasp types ("how do I pick this up?").

The paper leaves the choice of grasp type to the operator; its journal follow-up (Kopicki et al.,
IJRR 2016) plans with every learned type and ranks the results together. Here every demonstration
of the hand's library (one per grasp type: models/demonstrations/<hand>/defaults.yaml) plans on the
same surface features of the object, and the clusters of all of them form one ranked list.

Scores across demonstrations. The product of Eq. 19 is not comparable between models: its log is a
sum over the links that have a contact model (2 for a rim pinch, 5 or more for a power grasp), each
term a density whose scale depends on how concentrated the model's matches are on the object. So
each candidate's score is taken relative to its own demonstration's self-match, per factor:

    normalised = (log C(q) + sum_i log Q_i(x_i) - reference) / (L + 1),

reference the same sum for the demonstrated grasp (h_g) on the demonstration's own object (query
densities built there with the same settings), L the model's number of links. 0 is "as good a match
as the demonstration on its own object", -1 "one nat per factor worse"; the number of links and of
kernels cancels. The merged list is ranked as one demonstration's is (pipeline.grasp_quality.tiers:
predicted to hold and arriving clear first, ...), each tier by the normalised score.
"""

import dataclasses
import json
import time

import numpy as np
import yaml

from pipeline.demonstration import demo_dir, load_demonstration
from pipeline.errors import UserError
from pipeline.features import compute_features
from pipeline.grasp_quality import tiers
from pipeline.learn import as_plain, demonstration_cloud, learn
from pipeline.optimise import score
from pipeline.plan import PLAN_SCHEMA, grip_fingers, hand_setup, make_problem, plan, problem_surface
from pipeline.query_density import build_query_densities

AUTO = "auto"
TIER_WORDS = {
    0: "predicted to hold, arrives clear",
    1: "predicted to hold, not clear on arrival",
    2: "not predicted to hold, arrives clear",
    3: "not predicted to hold",
    4: "not assessed",
}


def library_demos(hand_id: str) -> list[str]:
    """The hand's library: its default demonstration of each grasp type (defaults.yaml), in the
    file's order."""
    path = demo_dir(hand_id) / "defaults.yaml"
    defaults = yaml.safe_load(path.read_text()) if path.is_file() else None
    if not defaults:
        raise UserError(f"hand {hand_id} has no demonstration library ({path})")
    return list(dict.fromkeys(defaults.values()))


@dataclasses.dataclass
class LibraryModel:
    """One demonstration of a library: the Demonstration, its LearnedModel, and its reference score
    (the demonstrated grasp's log C(q) + sum of link log densities on its own object) and number of
    factors (links + 1)."""

    demo: object
    learned: object
    reference: float
    factors: int


def reference_score(learned, demo, scenario) -> float:
    """The score (Eq. 19's log, without penalties) of the demonstrated grasp (h_g) on the
    demonstration's own object, query densities built there as the planner builds them on a novel
    one (seeded by the scenario, so the same every run)."""
    # Kept with the model (and in its model.json when saved), for the settings it was computed with.
    key = json.dumps(
        [scenario.seed, as_plain(scenario.planning.query), as_plain(scenario.learning.features),
         scenario.learning.cloud_spacing, as_plain(scenario.sensing)], sort_keys=True, default=str,
    )  # fmt: skip
    cached = learned.meta.get("reference_score")
    if isinstance(cached, dict) and cached.get("settings") == key:
        return float(cached["value"])
    rng = np.random.default_rng(scenario.seed)
    p, n = demonstration_cloud(demo, scenario)
    features = compute_features(p, n, scenario.learning.features)
    query = build_query_densities(learned, features, rng, scenario.planning.query)
    problem = make_problem(learned, features, query, scenario.planning, rng, cloud=(p, n))
    kin, _ = hand_setup(learned.hand_id)
    q_g = demo.joints("h_g", kin.hand)
    per_link = score(problem, learned.X_WH_g[None], q_g[None])[1]
    value = float(learned.hand_model.score_samples(q_g[None])[0] + per_link.sum())
    learned.meta["reference_score"] = {"value": value, "settings": key}
    return value


def learn_library(hand_id: str, scenario, partial: bool = False, learned: dict | None = None) -> list[LibraryModel]:
    """Learns (or takes from `learned`, {demonstration name: LearnedModel}) every demonstration of
    the hand's library and its reference score."""
    models = []
    for name in library_demos(hand_id):
        demo = load_demonstration(name, hand_id)
        model = (learned or {}).get(name) or learn(demo, scenario, partial=partial)
        models.append(LibraryModel(demo, model, reference_score(model, demo, scenario), len(model.contact_models) + 1))
    return models


@dataclasses.dataclass
class RankedGrasp:
    """One entry of the merged ranking: a cluster representative of one demonstration's plan."""

    demo: str
    grasp_type: str
    cluster: int  # index in that demonstration's PlanResult.clusters
    X_WH: np.ndarray  # (4, 4)
    q: np.ndarray  # (n_actuated,)
    opening: float
    score: float  # the raw Eq. 19 log score
    normalised: float
    tier: int  # pipeline.grasp_quality.tiers; 4: not assessed
    hold_margin: float | None
    predicted_fingers: list | None


@dataclasses.dataclass
class LibraryPlan:
    """The plans of every demonstration of a library on one object and their merged ranking."""

    models: list  # [LibraryModel]
    results: dict  # demonstration name -> PlanResult
    ranking: list  # [RankedGrasp], best first
    timings: dict

    def candidates(self) -> list[tuple]:
        """The ranking as the refinement walks it: [(X_WH, q, opening, Demonstration), ...]."""
        demos = {m.demo.name: m.demo for m in self.models}
        return [(g.X_WH, g.q, g.opening, demos[g.demo]) for g in self.ranking]

    @property
    def grid(self):
        """The perceived surface the plans ran on (the same cloud for every demonstration)."""
        return next(iter(self.results.values())).problem.scorer.grid

    def best_by_type(self) -> dict[str, RankedGrasp]:
        """Each demonstration's best entry in the merged ranking (its first), by demonstration."""
        best = {}
        for g in self.ranking:
            best.setdefault(g.demo, g)
        return best

    def reason(self, k: int = 0) -> str:
        """Why entry k of the ranking (the refinement's choice; 0 the first) was chosen, one line."""
        g = self.ranking[k]
        why = f"rank {k + 1} of {len(self.ranking)} in the merged list: {TIER_WORDS[g.tier]}"
        if g.hold_margin is not None:
            why += f" (margin {g.hold_margin:.2f})"
        why += f", normalised score {g.normalised:.2f}"
        others = [b for d, b in self.best_by_type().items() if d != g.demo]
        if k:
            above = sorted({r.demo for r in self.ranking[:k]})
            why += f"; the {k} ranked above it ({', '.join(above)}) were refused by the refinement"
        elif others:
            runner = min(others, key=lambda b: (b.tier, -b.normalised))
            tied = runner.tier == g.tier
            why += (
                f"; the next type, {runner.demo}, scored {runner.normalised:.2f} in the same tier"
                if tied
                else f"; no other type reached its tier (the next, {runner.demo}: {TIER_WORDS[runner.tier]})"
            )
        return why

    def explain(self, chosen: int | None = None) -> list[str]:
        """Lines: each type's best entry, and why the chosen one (index into ranking; None: the
        first) won."""
        best = self.best_by_type()
        lines = []
        for m in self.models:
            g = best.get(m.demo.name)
            if g is None:
                lines.append(f"  {m.demo.name:<28} no candidate")
                continue
            margin = "" if g.hold_margin is None else f", hold margin {g.hold_margin:.2f}"
            lines.append(
                f"  {m.demo.name:<28} best normalised score {g.normalised:7.2f} (raw {g.score:8.2f}): "
                f"{TIER_WORDS[g.tier]}{margin}"
            )
        if self.ranking:
            k = 0 if chosen is None else chosen
            lines.append(f"  chosen: {self.ranking[k].demo}, {self.reason(k)}")
        return lines


def plan_library(models: list, points: np.ndarray, normals: np.ndarray, scenario, rng, progress=None) -> LibraryPlan:
    """Plans every library model (LibraryModel) on one object's cloud (points, normals in world,
    (m, 3)), its surface features computed once; returns the LibraryPlan with the merged ranking."""
    t = {}
    t0 = time.perf_counter()
    features = compute_features(points, normals, scenario.learning.features)
    t["features_s"] = time.perf_counter() - t0
    results, ranking = {}, []
    surface = None
    # Each type's best `candidates` clusters are assessed, not more: for a type none of whose best
    # clusters holds, the library's other types are what is tried next (assessing on would cost each
    # type that does not suit the object several seconds).
    hold = dataclasses.replace(scenario.planning.hold, max_candidates=0)
    scenario = dataclasses.replace(scenario, planning=dataclasses.replace(scenario.planning, hold=hold))
    for m in models:
        t0 = time.perf_counter()
        # The collision points and their signed distance are the first plan's for every one (one hand).
        r = plan(m.learned, points, normals, scenario, rng, progress, features=features, surface=surface)
        surface = problem_surface(r.problem)
        t[f"plan_s/{m.demo.name}"] = time.perf_counter() - t0
        results[m.demo.name] = r
        ranking += _entries(m, r)
    # Best tier first, each by normalised score; ties keep the library's order.
    order = sorted(range(len(ranking)), key=lambda i: (ranking[i].tier, -ranking[i].normalised))
    return LibraryPlan(models, results, [ranking[i] for i in order], t)


def _entries(m: LibraryModel, r) -> list[RankedGrasp]:
    h = r.holdability
    n = len(h.holds) if h is not None else 0
    if n:
        kin, _ = hand_setup(m.learned.hand_id)
        reach = min(2, len(grip_fingers(m.learned, kin.hand)))
        reps = np.array([c["representative"] for c in r.clusters[:n]])
        tier = tiers(h, reach, r.clear[reps])
    out = []
    for k, c in enumerate(r.clusters):
        i = c["representative"]
        out.append(
            RankedGrasp(
                m.demo.name, m.demo.grasp_type, k, r.X_WH[i], r.q[i], float(r.openings[i]), float(r.scores[i]),
                float((r.scores[i] - m.reference) / m.factors), int(tier[k]) if k < n else 4,
                float(h.margin[k]) if k < n else None, list(h.reached[k]) if k < n else None,
            )
        )  # fmt: skip
    return out


def library_to_json(result: LibraryPlan, hand, meta: dict, top: int | None = None) -> dict:
    """Returns the plan.json document of a library plan (schema PLAN_SCHEMA): the merged ranking,
    each grasp with its demonstration and type, and each type's best ("types")."""
    clusters = []
    for rank, g in enumerate(result.ranking[:top] if top else result.ranking, start=1):
        r = result.results[g.demo]
        c = r.clusters[g.cluster]
        entry = {
            "rank": rank,
            "demo": g.demo,
            "grasp_type": g.grasp_type,
            "score": g.score,
            "normalised_score": round(g.normalised, 4),
            "tier": g.tier,
            "members": len(c["members"]),
            "X_WH": np.round(g.X_WH, 9).tolist(),
            "joints": {n: float(v) for n, v in zip(hand.actuated_joints, g.q, strict=True)},
            "arrival_opening": g.opening,
            "link_log_density": {n: float(v) for n, v in zip(r.links, r.per_link[c["representative"]], strict=True)},
        }
        if g.hold_margin is not None:
            entry.update(holds=g.tier <= 1, hold_margin=round(g.hold_margin, 3), fingers_reaching=g.predicted_fingers)
        clusters.append(entry)
    best = result.best_by_type()
    types = {
        m.demo.name: {
            "grasp_type": m.demo.grasp_type,
            "reference_score": round(m.reference, 4),
            "factors": m.factors,
            "best_normalised_score": None if m.demo.name not in best else round(best[m.demo.name].normalised, 4),
            "best_tier": None if m.demo.name not in best else best[m.demo.name].tier,
        }
        for m in result.models
    }
    return {
        "schema": PLAN_SCHEMA,
        **meta,
        "normalisation": "(score - the demonstration's own grasp's score on its own object) / (links + 1)",
        "types": types,
        "chosen": result.reason(0) if result.ranking else None,
        "timings_s": {k: round(v, 4) for k, v in result.timings.items()},
        "clusters": clusters,
    }
