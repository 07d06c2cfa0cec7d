"""The paper's evaluation in simulation (shared reference: evaluation-protocol.md): trials of a learned
grasp on objects, each planned, refined and executed by physics, and the summary tables.

A trial: the object rests on the table in one of its checked resting poses (a training object in
the demonstration's, or in its other ones as a row of their own), turned at random about the
vertical (by the trial's seed); the planner sees a dense cloud of it (or two depth views), offset
by a random pose error (localisation, scenario.evaluation: 2 mm and 2 degrees by default); plan ->
refine (collision queries and IK against the object where the planner saw it) -> joint-space plan
-> simulation, with the object's friction and mass drawn by the judge (pipeline.judge) from ranges
the planner does not know. Success: the object's centre at least 0.20 m above its start after the
hold, touched by at least two fingers; then the disturbance test (six pushes of 10 m_object N)
says how many it survives. The method's figure stands beside a baseline's: the demonstration's wrist
pose copied relative to the new object's bounding box, fingers closed the same way, through the same
refinement and physics.
"""

import dataclasses
import time
from pathlib import Path

import numpy as np
from pydrake.common.yaml import yaml_load_typed

from pipeline.demonstration import load_demonstration, place_frames
from pipeline.errors import UserError
from pipeline.files import write_text_atomically
from pipeline.judge import draw_physics
from pipeline.learn import learn
from pipeline.library import AUTO, learn_library, plan_library
from pipeline.meshcat_server import start_meshcat
from pipeline.objects import UserMeshConfig, load_object
from pipeline.paths import models_dir
from pipeline.plan import hand_setup, object_pose, plan
from pipeline.poses import pose_matrix, pose_offset
from pipeline.refine import refine
from pipeline.sensing import perceive
from pipeline.simulate import execute_plan
from pipeline.verify import Verifier, start_workers
from pipeline.workcell import Workcell, cloud_obstacle_sdf

METHODS = ("transfer", "baseline")
# The rows of Table I: the demonstration's object in its demonstrated resting pose, the same object
# in its other resting poses, and novel objects.
SPLITS = ("training", "training, other poses", "novel")


@dataclasses.dataclass
class ProtocolRow:
    # The hand and one of its demonstrations (models/demonstrations/<hand>/<demo>.yaml).
    hand: str = ""
    demo: str = ""
    # The novel objects (bundled ids, package:// URLs or mesh files); the training rows run the
    # demonstration on its own object.
    objects: list[str] = dataclasses.field(default_factory=list)


@dataclasses.dataclass
class Protocol:
    """An experiment as data (models/protocols/<name>.yaml, or a user's own file)."""

    # One line on what the experiment tests.
    description: str = ""
    # The test objects are seen from two depth views (partial), and the demonstration's too
    # (train_partial), instead of the full model.
    partial: bool = False
    train_partial: bool = False
    # The demonstration's object is also tried in its other resting poses, a row of its own.
    other_poses: bool = True
    rows: list[ProtocolRow] = dataclasses.field(default_factory=list)

    @property
    def pairs(self) -> list[tuple[str, list[str], str]]:
        """[(demonstration, [novel object, ...], hand id), ...]: run_trials' pairs."""
        return [(r.demo, list(r.objects), r.hand) for r in self.rows]

    def trial_pairs(self, hand: str | None = None, name: str = "the protocol") -> list[tuple[str, list[str], str]]:
        """run_trials' pairs of the rows of `hand` (None: every hand's), each demonstration's own
        object first (its training trials), then the row's novel objects; UserError when the
        protocol has no row for that hand."""
        rows = [r for r in self.pairs if hand is None or r[2] == hand]
        if not rows:
            hands = ", ".join(sorted({r[2] for r in self.pairs}))
            raise UserError(f"{name} has no rows for hand {hand} (it has: {hands})")
        return [(d, [load_demonstration(d, h).object.id, *objects], h) for d, objects, h in rows]


def available_protocols() -> list[str]:
    """The bundled protocols' names (models/protocols/*.yaml)."""
    return sorted(p.stem for p in (models_dir() / "protocols").glob("*.yaml"))


def load_protocol(name_or_path: str) -> Protocol:
    """Returns a bundled protocol by name (experiment1, ...) or a protocol YAML file; UserError on a
    missing or malformed one."""
    path = Path(name_or_path)
    if not name_or_path.endswith((".yaml", ".yml")):
        path = models_dir() / "protocols" / f"{name_or_path}.yaml"
        if not path.is_file():
            raise UserError(
                f"unknown protocol {name_or_path!r} (bundled: {', '.join(available_protocols())}, or a YAML file)"
            )
    if not path.is_file():
        raise UserError(f"protocol file not found: {path}")
    try:
        protocol = yaml_load_typed(schema=Protocol, filename=str(path))
    except Exception as e:
        raise UserError(f"malformed protocol ({path}): {str(e).splitlines()[0]}") from None
    if not protocol.rows or any(not r.hand or not r.demo for r in protocol.rows):
        raise UserError(f"malformed protocol ({path}): every row needs a hand and a demo, and there must be one")
    return protocol


@dataclasses.dataclass
class Trial:
    object: str
    demo: str
    split: str  # "training" (the demonstration's own object) or "novel"
    seed: int
    method: str
    success: bool
    failure_mode: str | None
    lift_m: float
    plan_s: float
    refine_s: float
    sim_s: float
    rest_pose: int
    yaw_deg: float
    candidates_rejected: int = 0
    # Why each rejected candidate was: {reason: count}.
    rejections: dict = dataclasses.field(default_factory=dict)
    fingers: list = dataclasses.field(default_factory=list)
    error: str | None = None
    html: str | None = None
    # The hand that ran it (hand description id).
    hand: str = ""
    # The judge's physics of this trial: the object's friction and the factor on its mass.
    object_friction: float = 0.0
    mass_scale: float = 1.0
    # The executed grasp: the fraction of the demonstrated opening the hand arrived with; the normal
    # force (N) of each finger on the object after the squeeze, and on the hand's other fingers; the
    # object's motion during the closing (mm, degrees), before the squeeze and during it (mm); the
    # largest normal force (N) the robot pressed it with before the closing (the arriving hand),
    # and when (s into the execution); the disturbance pushes survived (of 6).
    opening: float | None = None
    finger_forces_n: dict = dataclasses.field(default_factory=dict)
    finger_self_forces_n: dict = dataclasses.field(default_factory=dict)
    closing_motion_mm: float = 0.0
    closing_motion_deg: float = 0.0
    pushed_mm: float = 0.0
    squeeze_motion_mm: float = 0.0
    approach_force_n: float = 0.0
    approach_force_t: float | None = None
    disturbances_survived: int | None = None
    # When the simulation failed during the pushes, its error (the lift's verdict stands).
    disturbance_error: str | None = None
    # The planner's prediction for the executed candidate (pipeline.grasp_quality): the force its
    # predicted contacts resist in the weakest direction over the force needed, and the fingers
    # predicted to reach the surface; None when not assessed.
    hold_margin: float | None = None
    predicted_fingers: list | None = None
    # Verification (pipeline.verify): seconds, and whether the executed candidate held on the
    # perceived object (None: not verified).
    verify_s: float = 0.0
    # The executed candidate's largest normal force (N) on the perceived object before the closing,
    # over the verification's physics it was simulated in (None: not verified).
    verify_approach_force_n: float | None = None
    # The judge's simulation up to its verdict on the lift (the end of the hold), seconds: plan_s +
    # refine_s + verify_s + sim_lift_s is the trial from plan to lift; sim_s - sim_lift_s the
    # disturbance test after it.
    sim_lift_s: float = 0.0
    verified: bool | None = None
    # How far the executed candidate got on the perceived object (pipeline.verify.Verifier.score:
    # the physics it held in, plus the fraction of the height in the first it failed in; None: not
    # verified).
    verify_score: float | None = None
    # Planning rounds run: 1, and one more each time the checks left nothing to execute (verify.replans).
    plans: int = 1
    # Planning with the hand's whole library (--demo auto): the demonstration whose grasp was
    # executed, each library demonstration's best {name: [normalised score, rank tier]}
    # (pipeline.library), and why the executed one was chosen. None otherwise.
    chosen_demo: str | None = None
    type_scores: dict | None = None
    choice: str | None = None

    # The Meshcat replay written for this trial (run_trials' `out`), None when none was.
    replay: str | None = None

    def as_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d.pop("html")
        return d


def wilson95(successes: int, trials: int) -> tuple[float, float]:
    """The 95% Wilson score interval of a success rate."""
    if trials == 0:
        return 0.0, 1.0
    z = 1.959963984540054
    p = successes / trials
    centre = (p + z * z / (2 * trials)) / (1 + z * z / trials)
    half = z * np.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials)) / (1 + z * z / trials)
    # At 0 or n successes one bound is exactly 0 or 1; rounding leaves it a few ulps off (2.8e-17).
    lo, hi = float(max(0.0, centre - half)), float(min(1.0, centre + half))
    return (0.0 if successes == 0 else lo), (1.0 if successes == trials else hi)


def summary(trials: list[Trial]) -> dict:
    n = len(trials)
    k = sum(t.success for t in trials)
    return {"trials": n, "successes": k, "success_rate": k / n if n else 0.0, "wilson95": list(wilson95(k, n))}


def _placement(model, seed: int, poses: list[int] | None = None) -> tuple[int, float, np.random.Generator]:
    """(resting pose index, yaw in degrees, the trial's generator) of a seed: a resting pose among
    `poses` (None: all of the object's) by the seed, and a random turn."""
    rng = np.random.default_rng(seed)
    poses = list(range(len(model.rest_poses))) if poses is None else poses
    return poses[seed % len(poses)], float(rng.uniform(-180.0, 180.0)), rng


def rest_poses_of(model, demo, split: str) -> list[int] | None:
    """The resting poses a trial of `split` draws from: the demonstration's for "training", the
    others for "training, other poses", all for "novel" (None)."""
    if split == "training":
        return [demo.object.rest_pose]
    if split == "training, other poses":
        return [k for k in range(len(model.rest_poses)) if k != demo.object.rest_pose]
    return None


def _bbox_centre(model, X_WO: np.ndarray) -> np.ndarray:
    v = np.asarray(model.mesh.vertices) @ X_WO[:3, :3].T + X_WO[:3, 3]
    return 0.5 * (v.min(axis=0) + v.max(axis=0))


def run_trial(
    scenario,
    learned,
    demo,
    object_id: str,
    seed: int,
    method: str = "transfer",
    pose_noise: tuple[float, float] | None = None,
    meshcat=None,
    partial: bool = False,
    split: str | None = None,
    library: list | None = None,
) -> Trial:
    """One trial of a learned grasp on an object (bundled id, package:// URL or mesh file).

    pose_noise: (mm, degrees) of the planner's localisation error (None: scenario.evaluation's).
    partial: the planner and the refinement's collision queries see only the cloud of two simulated
    depth views (pipeline.sensing), never the true mesh; only the physics uses the true object.
    split: for the demonstration's own object, "training" (its demonstrated resting pose, the
    default) or "training, other poses". library: plan with these pipeline.library.LibraryModels
    (the hand's whole library) instead of `learned`; `demo` (None: none) then only places the object
    and names the split, as it does for the baseline."""
    return run_trial_detailed(
        scenario, learned, demo, object_id, seed, method, pose_noise, meshcat, partial, split=split, library=library
    )[0]


def _verify(scenario, workcell, candidates, refined, result, p, n, partial, demo, kin, rng, mass_kg):
    """(refined, verified, seconds, score, approach force): simulates the feasible candidates, best first, on the
    object as perceived, and returns the first that holds there (verified True), or, when none of
    verify.candidates does, the one that got furthest (Verifier.score; the best-ranked of equals;
    verified False); verified and score None when nothing was simulated (no feasible candidate, or
    verification off). The approach force: the returned candidate's largest (N) on the perceived
    object before the closing (Verifier.approach_force_n; None when not simulated). Each next
    feasible candidate is refined only when the one before it failed.
    mass_kg: the object's nominal mass. p, n: the cloud the planner saw and its normals."""
    verify_cfg = scenario.planning.verify
    if verify_cfg.candidates <= 0 or refined.plan is None:
        return refined, None, 0.0, None, None
    t0 = time.perf_counter()
    current, tried, verified = refined, 0, False
    rejected = list(refined.rejected)
    best = (-1.0, refined, rejected, None)
    with Verifier(scenario, result.grid, p, partial, rng, mass_kg, n) as verifier:
        while current.plan is not None and tried < verify_cfg.candidates:
            tried += 1
            score = verifier.score(current.plan)
            if score > best[0]:
                # What was rejected before this candidate, as its trial reports.
                best = (score, current, list(rejected), verifier.approach_force_n)
            if score >= len(verifier.physics):
                verified = True
                break
            current = refine(
                workcell, candidates, demo, kin, scenario.refine, scenario.motion, rng, start=current.cluster + 1
            )
            rejected += current.rejected
    score, chosen, chosen_rejected, force = best
    return dataclasses.replace(chosen, rejected=chosen_rejected), verified, time.perf_counter() - t0, score, force


def run_trial_detailed(
    scenario, learned, demo, object_id, seed, method="transfer", pose_noise=None, meshcat=None, partial=False,
    progress=None, split=None, library=None,
) -> tuple[Trial, dict]:  # fmt: skip
    """run_trial, and what its stages made: {"X_WO" (the true pose), "X_seen" (where the planner saw
    it), "points", "normals" (the cloud the planner saw; None for the baseline), "plan" (PlanResult,
    a library's LibraryPlan, or None), "refined" (Refined), "execution_s" (the simulated plan's
    length, 0 when nothing was executed), "physics" (the judge's draw)}."""
    if method == "transfer":
        # The verification's workers import Drake while this process plans (pipeline.verify).
        start_workers(scenario.planning.verify)
    model = load_object(object_id, **scenario.user_mesh.options(), simulation=scenario.simulation)
    if split is None:
        split = "training" if demo is not None and model.id == demo.object.id else "novel"
    rest, yaw, rng = _placement(model, seed, rest_poses_of(model, demo, split))
    cfg = scenario.planning
    judge = scenario.evaluation
    if pose_noise is None:
        pose_noise = (judge.pose_noise_mm, judge.pose_noise_deg)
    # The judge's physics come from a stream of their own: the planner's draws never depend on them.
    physics = draw_physics(judge, np.random.default_rng([seed, 0x6A7564]))
    # The object stands where the demonstration's stood (within the arm's reach for that grasp type).
    xy = list(demo.object.xy) if demo is not None else list(cfg.object_xy)
    placed = dataclasses.replace(cfg, object_xy=xy, object_rest_pose=rest, object_yaw_deg=yaw)
    X_WO = object_pose(model, placed)
    hand_id = library[0].learned.hand_id if library else learned.hand_id
    kin, _ = hand_setup(hand_id)
    t0 = time.perf_counter()
    p = n = result = None
    # Where the robot perceives the object: everything before execution sees it there.
    X_seen = pose_offset(rng, *pose_noise, _bbox_centre(model, X_WO)) @ X_WO
    verify_cfg = scenario.planning.verify

    def plan_once():
        if library:
            return plan_library(library, p, n, scenario, rng, progress)
        return plan(learned, p, n, scenario, rng, progress)

    if method == "transfer":
        p, n = perceive(model, X_seen, rng, partial, scenario.sensing, cfg.cloud_spacing)
        result = plan_once()
        candidates = result.candidates()
    elif method == "baseline":
        if demo is None:
            raise UserError("the baseline replays a demonstration: it needs one (not --demo auto)")
        demo_model = load_object(demo.object.id)
        _, X_WO_demo = place_frames(demo, demo_model)
        X_WH = pose_matrix(demo.point("h_g").X_WH).copy()
        X_WH[:3, 3] += _bbox_centre(model, X_seen) - _bbox_centre(demo_model, X_WO_demo)
        candidates = [(X_WH, demo.joints("h_g", kin.hand))]
    else:
        raise UserError(f"method must be one of {', '.join(METHODS)}, not {method!r}")
    plan_s = time.perf_counter() - t0
    if partial and method == "transfer":
        workcell = Workcell(scenario, cloud_obstacle_sdf(p), None)
    else:
        workcell = Workcell(scenario, str(model.sdf_path), X_seen)
    refined = refine(workcell, candidates, demo, kin, scenario.refine, scenario.motion, rng)
    refine_s, verify_s, verified, score, plans = refined.refine_s, 0.0, None, None, 1
    verify_force = None
    if method == "transfer":

        def nothing_to_execute(refined, verified) -> bool:
            return refined.plan is None or (verify_cfg.candidates > 0 and not verified)

        # The robot is told the object's nominal mass (the judge draws the true one around it).
        refined, verified, verify_s, score, verify_force = _verify(
            scenario, workcell, candidates, refined, result, p, n, partial, demo, kin, rng, model.mass
        )
        fallback = (score, result, refined, verified, verify_force)
        # When the planner's own checks leave nothing to execute (no feasible candidate, or none that
        # holds on the object as perceived), it plans again on the same cloud: the optimiser's next
        # restarts, from the trial's stream. Measured on experiment 1 (one plan each): verified grasps
        # lifted in 38 of 39 novel trials, unverified ones in 3 of 17, and 7 had no feasible candidate;
        # verifying deeper in the same plan gained 1 of 18, its feasible candidates used up. One
        # replan: 8 of 96 trials gained, none lost (README, Measured here).
        while nothing_to_execute(refined, verified) and plans <= verify_cfg.replans:
            plans += 1
            t0 = time.perf_counter()
            result = plan_once()
            candidates = result.candidates()
            plan_s += time.perf_counter() - t0
            refined = refine(workcell, candidates, demo, kin, scenario.refine, scenario.motion, rng)
            refine_s += refined.refine_s
            refined, verified, s, score, verify_force = _verify(
                scenario, workcell, candidates, refined, result, p, n, partial, demo, kin, rng, model.mass
            )
            verify_s += s
            best_score, _, best_refined, _, _ = fallback
            if (best_refined.plan is None and refined.plan is not None) or (score or 0.0) > (best_score or 0.0):
                fallback = (score, result, refined, verified, verify_force)
        if nothing_to_execute(refined, verified):
            # None verified: of all rounds' simulated candidates, the one that got furthest on the
            # perceived object (the earliest of equals; verification off: the first feasible).
            score, result, refined, verified, verify_force = fallback
    base = dict(
        object=object_id,
        demo=demo.name if demo is not None else AUTO,
        hand=hand_id,
        split=split,
        seed=seed,
        method=method,
        plan_s=plan_s,
        refine_s=refine_s,
        rest_pose=rest,
        yaw_deg=yaw,
        candidates_rejected=len(refined.rejected),
        rejections={r: sum(1 for _, x in refined.rejected if x == r) for r in sorted({x for _, x in refined.rejected})},
        object_friction=physics.object_friction,
        mass_scale=physics.mass_scale,
        verify_s=verify_s,
        verified=verified,
        verify_score=None if score is None else round(score, 3),
        verify_approach_force_n=None if verify_force is None else round(verify_force, 2),
        plans=plans,
    )
    if library and method == "transfer":
        base["type_scores"] = {d: [round(g.normalised, 3), g.tier] for d, g in result.best_by_type().items()}
    detail = {
        "X_WO": X_WO, "X_seen": X_seen, "points": p, "normals": n, "plan": result, "refined": refined,
        "execution_s": 0.0, "physics": physics,
    }  # fmt: skip
    if refined.plan is None:
        return Trial(success=False, failure_mode=refined.failure_mode, lift_m=0.0, sim_s=0.0, **base), detail
    execution = execute_plan(
        scenario, str(model.sdf_path), X_WO, refined.plan, meshcat=meshcat, physics=physics, disturbance=True
    )
    detail["execution_s"] = refined.plan.duration
    r = execution.result
    if library and method == "transfer":
        chosen = result.ranking[refined.cluster]
        base["chosen_demo"] = chosen.demo
        base["choice"] = result.reason(refined.cluster)
        if chosen.hold_margin is not None:
            base["hold_margin"] = round(chosen.hold_margin, 3)
            base["predicted_fingers"] = list(chosen.predicted_fingers)
    elif (hold := result.holdability if result is not None else None) is not None and refined.cluster < len(hold.holds):
        base["hold_margin"] = round(float(hold.margin[refined.cluster]), 3)
        base["predicted_fingers"] = list(hold.reached[refined.cluster])
    trial = Trial(
        success=r.success,
        failure_mode=r.failure_mode,
        lift_m=r.lift_m,
        sim_s=r.wall_s,
        sim_lift_s=r.lift_wall_s,
        fingers=r.fingers_in_contact,
        html=r.html,
        opening=refined.opening,
        finger_forces_n=r.finger_forces_n,
        finger_self_forces_n=r.finger_self_forces_n,
        closing_motion_mm=round(1000 * r.closing_motion_m, 2),
        closing_motion_deg=round(r.closing_motion_deg, 2),
        pushed_mm=round(1000 * r.pushed_m, 2),
        squeeze_motion_mm=round(1000 * r.squeeze_motion_m, 2),
        approach_force_n=round(r.approach_force_n, 2),
        approach_force_t=None if r.approach_force_t is None else round(r.approach_force_t, 2),
        disturbances_survived=r.disturbances_survived,
        disturbance_error=r.disturbance_error,
        **base,
    )
    return trial, detail


def check_objects(object_ids, user_mesh=None, simulation=None) -> dict:
    """Loads (and so checks) every object before the first trial, user meshes as `user_mesh`
    (pipeline.objects.UserMeshConfig) says, their resting poses checked with `simulation`'s settings
    (pipeline.scene.SimulationConfig; None: the defaults); returns {id: ObjectModel}. A bad one
    raises UserError at once, not an hour in."""
    options = (user_mesh or UserMeshConfig()).options()
    return {o: load_object(o, **options, simulation=simulation) for o in object_ids}


def run_trials(
    scenario,
    pairs,
    seeds: int,
    methods=("transfer",),
    pose_noise=None,
    out=None,
    progress=None,
    partial=False,
    train_partial=False,
    other_poses: bool = False,
    first_seed: int = 0,
    library: bool = False,
):
    """Runs every (demonstration, object) pair over `seeds` seeds (first_seed, first_seed + 1, ...)
    and `methods`; returns the Trials.

    pairs: [(demonstration name, [object, ...]) or (demonstration name, [object, ...], hand id), ...];
    a pair without a hand runs on the scenario's, one with a hand on that hand (and the arm its
    description names, unless the scenario names one). pose_noise: (mm, degrees), None: the
    scenario's. out: a folder for each transfer trial's Meshcat replay (None: none). progress:
    called with (done, total, trial) after each trial. partial: the planner sees two depth views of
    each object (pipeline.sensing); train_partial: the models are learned from two depth views of
    the demonstration's object too. other_poses: the demonstration's object is also tried in its
    other resting poses, a row of its own ("training, other poses"). library: every transfer trial
    plans with its hand's whole library (pipeline.library) instead of the pair's demonstration, which
    still places the object and names the split; a pair whose demonstration is "auto" has none (the
    object stands at the scenario's planning.object_xy, in any resting pose, a novel trial).
    """
    pairs = [(p[0], p[1], p[2] if len(p) > 2 else scenario.hand) for p in pairs]
    scenarios = {h: dataclasses.replace(scenario, hand=h) for _, _, h in pairs}
    demos = {(h, name): None if name == AUTO else load_demonstration(name, h) for name, _, h in pairs}
    models = check_objects({o for _, objects, _ in pairs for o in objects}, scenario.user_mesh, scenario.simulation)

    def splits(demo, o):
        if demo is None or models[o].id != demo.object.id:
            return ["novel"]
        more = other_poses and len(models[o].rest_poses) > 1
        return ["training", "training, other poses"] if more else ["training"]

    jobs = [
        (h, d, o, sp, s, m)
        for d, objects, h in pairs
        for o in objects
        for sp in splits(demos[h, d], o)
        for m in methods
        for s in range(first_seed, first_seed + seeds)
    ]
    learned, libraries = {}, {}
    trials = []
    meshcat = None
    if out is not None:
        meshcat = start_meshcat()
    several_hands = len(scenarios) > 1
    for k, (h, d, o, sp, s, m) in enumerate(jobs):
        demo = demos[h, d]
        with_library = library or demo is None
        if with_library and h not in libraries:
            libraries[h] = learn_library(h, scenarios[h], partial=train_partial)
        if not with_library and (h, d) not in learned:
            learned[h, d] = learn(demo, scenarios[h], partial=train_partial)
        if meshcat is not None:
            meshcat.Delete()
        try:
            viewer = meshcat if m == "transfer" else None
            t = run_trial(
                scenarios[h], learned.get((h, d)), demo, o, s, m, pose_noise, viewer, partial, split=sp,
                library=libraries.get(h) if with_library else None,
            )  # fmt: skip
        except (UserError, ValueError, RuntimeError) as e:
            # A trial that raises is recorded as failed, with its error, and the run goes on.
            error = f"{type(e).__name__}: {e}"
            name = demo.name if demo is not None else AUTO
            t = Trial(o, name, sp, s, m, False, "error", 0.0, 0.0, 0.0, 0.0, -1, 0.0, error=error, hand=h)
        if out is not None and t.html is not None:
            name = f"{h}__{d}" if several_hands else d
            tag = "" if sp != "training, other poses" else "__other_pose"
            replay = Path(out) / f"{name}__{_short(o)}{tag}__{m}__seed{s}.html"
            write_text_atomically(replay, t.html)
            t.html, t.replay = None, str(replay)
        trials.append(t)
        if progress is not None:
            progress(k + 1, len(jobs), t)
    return trials


def _short(object_id: str) -> str:
    return Path(object_id).stem if ("/" in object_id or "." in object_id) else object_id


def tables(trials: list[Trial]) -> str:
    """Table I (success by split, method beside baseline) and Table II (per pair), as the paper lays
    them out, with the median time per trial by stage."""
    methods = [m for m in METHODS if any(t.method == m for t in trials)]

    def cell(ts):
        s = summary(ts)
        if not s["trials"]:
            return "-"
        lo, hi = s["wilson95"]
        return f"{s['successes']}/{s['trials']} ({100 * s['success_rate']:.0f}%, {100 * lo:.0f}-{100 * hi:.0f})"

    lines = ["Table I: successes / trials (rate, 95% Wilson interval)"]
    lines.append(f"  {'split':<23}" + "".join(f"{m:<28}" for m in methods))
    for split in SPLITS:
        if split == "training, other poses" and not any(t.split == split for t in trials):
            continue
        row = [cell([t for t in trials if t.split == split and t.method == m]) for m in methods]
        lines.append(f"  {split:<23}" + "".join(f"{c:<28}" for c in row))
    lines.append(f"  {'all':<23}" + "".join(f"{cell([t for t in trials if t.method == m]):<28}" for m in methods))
    lines.append("")
    lines.append("Table II: per pair")
    several_hands = len({t.hand for t in trials}) > 1
    w = 39 if several_hands else 27
    head = "hand/demonstration" if several_hands else "demonstration"
    lines.append(f"  {head:<{w}}{'object':<26}{'split':<23}" + "".join(f"{m:<28}" for m in methods))
    pairs = list(dict.fromkeys((t.hand, t.demo, t.object, t.split) for t in trials))
    for h, d, o, sp in pairs:
        ts = [t for t in trials if (t.hand, t.demo, t.object, t.split) == (h, d, o, sp)]
        name = f"{h}/{d}" if several_hands else d
        lines.append(
            f"  {name:<{w}}{_short(o):<26}{sp:<23}"
            + "".join(f"{cell([t for t in ts if t.method == m]):<28}" for m in methods)
        )
    modes = {}
    for t in trials:
        if not t.success:
            modes[(t.method, t.failure_mode)] = modes.get((t.method, t.failure_mode), 0) + 1
    if modes:
        lines.append("")
        lines.append("Failures: " + "; ".join(f"{m} {f}: {n}" for (m, f), n in sorted(modes.items(), key=str)))
    pushes = [t for t in trials if t.disturbances_survived is not None and t.success]
    if pushes:
        lines.append("")
        for m in methods:
            ts = [t.disturbances_survived for t in pushes if t.method == m]
            if ts:
                counts = ", ".join(f"{k}/6: {ts.count(k)}" for k in range(6, -1, -1) if ts.count(k))
                lines.append(
                    f"Disturbance test ({m}, lifted trials; pushes of 10 m_object N along +-x, +-y, +-z "
                    f"survived): {counts}; all six in {ts.count(6)} of {len(ts)}"
                )
    lines.append("")
    for m in methods:
        ts = [t for t in trials if t.method == m]
        # Over the trials that reached each stage (a trial refused at refinement simulates nothing).
        med = {}
        for k in ("plan_s", "refine_s", "verify_s", "sim_s"):
            ran = [getattr(t, k) for t in ts if getattr(t, k) > 0]
            med[k] = f"{np.median(ran):.1f} s ({len(ran)})" if ran else "-"
        lines.append(
            f"Median time per {m} trial, over the trials that ran the stage: plan {med['plan_s']}, "
            f"refine {med['refine_s']}, verify {med['verify_s']}, simulate {med['sim_s']}"
        )
        executed = [t for t in ts if t.sim_s > 0]
        if executed:
            to_lift = [t.plan_s + t.refine_s + t.verify_s + t.sim_lift_s for t in executed]
            whole = [t.plan_s + t.refine_s + t.verify_s + t.sim_s for t in executed]
            lines.append(
                f"Median {m} trial from plan to the lift's verdict {np.median(to_lift):.1f} s, with the "
                f"disturbance test {np.median(whole):.1f} s ({len(executed)} executed)"
            )
    return "\n".join(lines)
