"""Refinement of grasp candidates with Drake: collision queries and arm inverse kinematics.

The winning candidates of the optimisation are walked down in rank; the first whose pre-grasp,
approach and grasp are collision-free (within a small tolerance at the grasp, where hand and object
touch by design) and reachable by the arm, with a collision-free path from home, is chosen. Each
rejected candidate records why. A given motion (a demonstration's, the scripted grasp's) gets its arm
knots here too (plan_motion), through the same knot builder (pipeline.trajectory.grasp_plan).
"""

import dataclasses
import time
from collections import Counter

import numpy as np

from pipeline.poses import pose_matrix
from pipeline.trajectory import GraspMotion, UnreachableError, arm_path, grasp_plan, interpolate_poses, path_violation


@dataclasses.dataclass
class RefineConfig:
    # Ranked clusters tried, best first, before the search gives up ("no feasible candidate"): of each
    # demonstration, when a library's merged ranking mixes several.
    max_candidates: int = 20
    # A candidate whose wrist centre lies more than this (m) outside the arm's reach (pipeline.scene.
    # ArmReach: a condition no inverse kinematics can beat) is refused as "unreachable (out of the
    # arm's reach)" before any other check, and does not count among the max_candidates tried. Why:
    # in experiment 1's trials that found nothing feasible, 11-17 of the 20 candidates tried were
    # unreachable, while lower-ranked ones were never tried. None: every candidate is tried.
    reach_tolerance: float | None = 0.005
    # Clearance (m) the arm keeps from the object, the table, its hand and itself, everywhere; at the
    # grasp it is solved with arm_margin more where it can be.
    clearance: float = 0.003
    arm_margin: float = 0.02
    # Depth (m) the hand may touch the table by (a pinch of something low grazes it, as the
    # optimiser allows).
    table_penetration: float = 0.003
    # Depth (m) the open hand may press into the object at the grasp and graze it at the pre-grasp and
    # on the approach: the fingers close until they touch, so the hand need not arrive in contact.
    # A trade, measured: at 4 mm on the approach a thumb knocked the water glass over; at 1 mm the
    # thin tablet tube's own pinch was refused (its fingers pass a millimetre from it, less than the
    # localisation error); at 2 mm (3 at the grasp) both lift 3/3.
    grasp_penetration: float = 0.003
    approach_penetration: float = 0.002
    # Wrist poses checked (and solved) along the approach, pre-grasp and grasp excluded.
    approach_samples: int = 3
    # Joint-space samples checked on the way from home to the pre-grasp: at least path_samples per
    # segment, and one per path_step (rad) of the joint that moves most (about 8 mm of the hand's
    # travel at the LWR's reach).
    path_samples: int = 24
    path_step: float = 0.01
    # The largest step (rad, any arm joint) between consecutive knots of the approach, which spans a
    # few centimetres of the wrist's travel: more means the IK jumped between the arm's redundant
    # configurations.
    max_knot_step: float = 0.35
    # Height (m) of the via point above the pre-grasp when the direct path collides.
    via_height: float = 0.15
    # How open the hand arrives, as fractions of the demonstrated opening h_t - h_g, tried in turn
    # while the open hand collides, after the candidate's own (the optimiser's choice: no link below
    # the table, clear of the object as its probes see it): wider, then narrower, down to arriving
    # at the contact configuration itself (0).
    openings: list[float] = dataclasses.field(default_factory=lambda: [1.0, 1.5, 2.0, 0.5, 0.25, 0.1, 0.0])
    # Random restarts of each inverse-kinematics solve after the seeded one (they cost time only when a
    # solve fails: at 2, lift poses the arm reaches from elsewhere were refused as unreachable).
    ik_restarts: int = 5
    # SNOPT's major-iteration limits of the solves with a minimum-distance constraint: the clearance,
    # and the optional arm_margin more at the grasp. A start that fails runs to the limit (SNOPT's
    # default, 1000, is 1-6 s with the object's distance queries). Measured on 11 slow trials of
    # experiment 1: 541 s of refinement, 536 s of it in failed starts (404 s in margin solves, 53 of
    # 71 failed from every start); every one of 87 successful starts needed at most 500 iterations,
    # every one of 18 margin ones at most 200. Dropping the margin's restarts instead lost 4 of the
    # 8 lifts.
    ik_iterations: int = 500
    margin_iterations: int = 200
    # Wrist poses solved and checked along the lift, between the grasp and the top (the arm carrying
    # the closed hand must not fold into it, nor change its configuration on the way: no two knots
    # in a row more than max_knot_step apart).
    lift_samples: int = 2
    # Hand configurations checked against the table along the fingers' closing sweep, as fractions
    # of the way from the contact configuration back to the arrival opening (the fingers touch the
    # object on the way by design; a finger that touches the table stops there).
    closing_sweep: list[float] = dataclasses.field(default_factory=lambda: [0.25, 0.5, 0.75])


@dataclasses.dataclass
class Refined:
    """The chosen candidate and its joint-space plan, or why none was feasible."""

    # Index into the plan's clusters of the chosen one, None if none.
    cluster: int | None
    plan: object | None  # pipeline.trajectory.JointPlan
    X_WH: np.ndarray | None
    # (cluster rank, reason) for every rejected candidate, in order.
    rejected: list
    refine_s: float = 0.0
    # The fraction of the demonstrated opening the chosen candidate's hand arrives with.
    opening: float | None = None

    @property
    def failure_mode(self) -> str | None:
        """None when a candidate was chosen; otherwise the commonest reason the candidates were
        rejected for, by the protocol's names: "unreachable" (its variants counted together) or one
        collision ("collision (hand-table) at the grasp", ...); ties go to the first in that order."""
        if self.cluster is not None:
            return None
        # Counted over every rejection: a trial whose candidates were mostly beyond the arm is
        # "unreachable" even when a few also collided (the hand's own collisions are checked before
        # the inverse kinematics, so a colliding candidate is never tried for reach).
        counts = Counter("unreachable" if r.startswith("unreachable") else r for _, r in self.rejected)
        names = [r for r in counts if r == "unreachable" or r.startswith("collision")]
        if not names:
            return "no feasible candidate"
        return min(names, key=lambda r: (-counts[r], r != "unreachable", r))


def _with_margin(workcell, cfg: RefineConfig, X_WH, q_open, q_arm, restarts, rng):
    """q_arm (n_arm,) at the grasp X_WH (4, 4), or, where the arm lacks cfg.arm_margin's room to spare
    there, the arm solved again from it with that room where it can be (workcell.resolve_clear)."""
    if workcell.arm_violation(q_arm, q_open, cfg.clearance + cfg.arm_margin) is None:
        return q_arm
    q_clear = workcell.resolve_clear(
        X_WH, q_open, q_arm, cfg.clearance, cfg.arm_margin, restarts=restarts, rng=rng, near=True
    )
    return q_arm if q_clear is None else q_clear


def _lift(workcell, cfg: RefineConfig, X_WH, X_lift, q_grasp, q, restarts, rng):
    """(q_lift, None) when the arm at q_grasp can carry the hand, closed at q, from X_WH straight up
    to X_lift (4, 4): the arm clear of everything (the hand it carries included) at the top and along
    the way, and the wrist's intermediate poses solved near the joint-space blend with no two knots in
    a row more than cfg.max_knot_step apart (the same branch of the arm all the way). Else (q_lift or
    None, why): q_lift when only the continuity failed (a configuration that reaches the top)."""
    q_lift, why = workcell.solve_arm_clear(X_lift, q, q_grasp, cfg.clearance, restarts=restarts, rng=rng, near=True)
    if q_lift is None:
        return None, "unreachable (lift)" if why == "unreachable" else why + " in the lift"
    _, why = workcell.solve_approach(
        X_WH, X_lift, q_grasp, q_lift, q, cfg.lift_samples, cfg.max_knot_step, restarts, rng
    )  # fmt: skip
    if why is not None:
        return q_lift, "unreachable (no continuous lift)" if why.startswith("unreachable") else why + " in the lift"
    for t in np.linspace(0.0, 1.0, cfg.lift_samples + 2):
        why = workcell.arm_violation((1 - t) * q_grasp + t * q_lift, q, cfg.clearance)
        if why is not None:
            return None, why + " in the lift"
    return q_lift, None


def _motion_for(workcell, cfg: RefineConfig, motion, X_WH, q, X_pre, q_open, fingers, rng):
    """Returns (JointPlan, None) for a candidate's motion (wrist X_WH, contact configuration q, the
    hand arriving at q_open), or (None, reason)."""
    home = np.asarray(workcell.station.arm.home, float)
    restarts = cfg.ik_restarts
    # The hand where it arrives, at the grasp and at the pre-grasp and along the approach, does not
    # depend on the arm: checked first, with no inverse kinematics.
    free = workcell.free_hand
    why = free.violation(X_WH, q_open, cfg.grasp_penetration, cfg.table_penetration)
    if why is not None:
        return None, why + " at the grasp"
    why = free.violation(X_pre, q_open, cfg.approach_penetration, cfg.table_penetration)
    if why is not None:
        return None, why + " at the pre-grasp"
    for X in interpolate_poses(X_pre, X_WH, cfg.approach_samples):
        why = free.violation(X, q_open, cfg.approach_penetration, cfg.table_penetration)
        if why is not None:
            return None, why + " on the approach"
    for f in cfg.closing_sweep:
        why = free.violation(X_WH, q + f * (np.asarray(q_open) - q), np.inf, cfg.table_penetration)
        if why is not None:
            return None, why + " in the closing"
    # Reachability first, so that an unreachable pose says so (and not "collision").
    q_grasp = workcell.solve_ik(X_WH, q_open, home, None, restarts=restarts, rng=rng)
    if q_grasp is None:
        return None, "unreachable"
    # The hand arrives open; closing is the physics' business. The IK keeps the arm clear; a hand
    # that must graze the table to be there is judged by the check that follows.
    # (The hand's pose is fixed there, so only an arm collision can be solved away.)
    # The arm with room to spare around the grasp, so that the approach's poses have clear
    # configurations near it.
    q_grasp = _with_margin(workcell, cfg, X_WH, q_open, q_grasp, restarts, rng)
    # The lift, before anything is solved from the grasp's arm configuration: the arm carries the
    # closed hand straight up, so its configuration at the grasp must leave it a continuous path
    # there (a grasp solved from home can sit at a joint's limit, where the lift's solve finds
    # another of the arm's configurations and the hand, holding the object, swings through an arc:
    # measured, joint 1 turning 3.1 rad in the lift of a tea cup). Where it does not, the grasp is
    # solved again near the lift's configuration, and the lift again from there.
    X_lift = np.array(X_WH, float)
    X_lift[2, 3] += motion.lift_m
    q_lift, why = _lift(workcell, cfg, X_WH, X_lift, q_grasp, q, restarts, rng)
    if why is not None and q_lift is not None:
        q_alt = workcell.solve_ik(X_WH, q_open, q_lift, None, restarts=restarts, rng=rng, near=True)
        if q_alt is not None:
            q_alt = _with_margin(workcell, cfg, X_WH, q_open, q_alt, restarts, rng)
            q_again, why_again = _lift(workcell, cfg, X_WH, X_lift, q_alt, q, restarts, rng)
            if why_again is None:
                q_grasp, q_lift, why = q_alt, q_again, None
    if why is not None:
        return None, why
    why = workcell.violation(q_grasp, q_open, cfg.clearance, cfg.grasp_penetration, cfg.table_penetration)
    if why is not None:
        return None, why + " at the grasp"
    # The closed hand too: the arm must not be in the fingers' way when they close on the object.
    why = workcell.arm_violation(q_grasp, q, cfg.clearance)
    if why is not None:
        return None, why + " at the grasp"
    q_pre = workcell.solve_ik(X_pre, q_open, q_grasp, None, restarts=restarts, rng=rng, near=True)
    if q_pre is None:
        return None, "unreachable"
    why = workcell.violation(q_pre, q_open, cfg.clearance, cfg.approach_penetration, cfg.table_penetration)
    if why is not None:
        if "arm" not in why:
            return None, why + " at the pre-grasp"
        q_pre = workcell.solve_ik(X_pre, q_open, q_pre, cfg.clearance, restarts=restarts, rng=rng, near=True)
        why = "unreachable" if q_pre is None else workcell.violation(
            q_pre, q_open, cfg.clearance, cfg.approach_penetration, cfg.table_penetration
        )  # fmt: skip
        if why is not None:
            return None, why + " at the pre-grasp" if why != "unreachable" else why
    # The approach, solved at intermediate wrist poses (no penetration of the object on the way),
    # each knot near the joint-space blend of the pre-grasp's and the grasp's, and no two in a row
    # far apart: a knot on another of the arm's redundant configurations makes the spline swing the
    # hand through the object.
    approach, why = workcell.solve_approach(
        X_pre, X_WH, q_pre, q_grasp, q_open, cfg.approach_samples, cfg.max_knot_step, restarts, rng
    )
    if why is not None:
        return None, why
    for q_k in approach:
        why = workcell.violation(q_k, q_open, cfg.clearance, cfg.approach_penetration, cfg.table_penetration)
        if why is not None:
            return None, why + " on the approach"
    # Home -> pre-grasp: direct if clear, else through a via point above the pre-grasp.
    graze = (cfg.path_samples, cfg.clearance, cfg.approach_penetration, cfg.table_penetration)
    way = [home, q_pre]
    if path_violation(workcell, home, q_pre, q_open, *graze) is not None:
        X_via = np.array(X_pre, float)
        X_via[2, 3] += cfg.via_height
        q_via = workcell.solve_ik(X_via, q_open, q_pre, cfg.clearance, restarts=restarts, rng=rng, near=True)
        if q_via is None or any(
            path_violation(workcell, a, b, q_open, *graze) is not None for a, b in ((home, q_via), (q_via, q_pre))
        ):
            return None, "collision on the path from home"
        way = [home, q_via, q_pre]
    plan = grasp_plan(
        way, approach, q_grasp, q_lift, q_open, q, fingers, motion, workcell.velocity_limits,
        workcell.station.hand.closing.speed,
    )  # fmt: skip
    # The drives follow a spline through the knots, not straight lines between them: the path that
    # is executed is the one checked, from home to the pre-grasp, densely enough that the hand moves
    # less than a centimetre between checks (sparser, a swipe past a 3 cm tube went unseen), and the
    # hand touching nothing.
    t_pre = plan.knots[plan.i_pre][0]
    travel = sum(float(np.max(np.abs(b - a))) for a, b in zip(way[:-1], way[1:], strict=True))
    samples = max(cfg.path_samples * (len(way) - 1), int(np.ceil(travel / cfg.path_step)))
    for q_arm in arm_path(plan, 0.0, t_pre, samples):
        why = workcell.violation(q_arm, q_open, cfg.clearance, 0.0, 0.0)
        if why is not None:
            return None, why + " on the path from home"
    # And the approach, as executed, with the approach's tolerance.
    for q_arm in arm_path(plan, t_pre, plan.t_close, 4 * (len(approach) + 1)):
        why = workcell.violation(q_arm, q_open, cfg.clearance, cfg.approach_penetration, cfg.table_penetration)
        if why is not None:
            return None, why + " on the approach"
    return plan, None


def grasp_motion_of(demo, hand, kin, X_WH: np.ndarray, q: np.ndarray):
    """Returns (X_WH_pre (4, 4), q_open (n_actuated,)) of a candidate grasp (wrist X_WH, joints q at
    contact): the demonstrated approach's pre-grasp h_t relative to h_g carried to X_WH, and the
    hand opened by the demonstrated h_t - h_g."""
    X_gt = np.linalg.inv(pose_matrix(demo.point("h_g").X_WH)) @ pose_matrix(demo.point("h_t").X_WH)
    q_t, q_g = demo.joints("h_t", hand), demo.joints("h_g", hand)
    q_open = kin.clamp((q + (q_t - q_g))[None])[0]
    return np.asarray(X_WH) @ X_gt, q_open


def closing_fingers(demo, hand) -> list[str]:
    """The fingers that close until contact and squeeze: those the demonstration gripped with (all of
    the hand's closing section when it does not say)."""
    named = [f for f in demo.grip_fingers if f in hand.closing.fingers]
    return named or list(hand.closing.fingers)


def refine(
    workcell, candidates, demo, kin, cfg: RefineConfig, motion, rng: np.random.Generator, start: int = 0
) -> Refined:
    """Walks down ranked candidates [(X_WH (4, 4), q (n_actuated,)), (X_WH, q, opening) or (X_WH, q,
    opening, Demonstration), ...] from index `start` and returns the first feasible one with its
    JointPlan (Refined), or every rejection's reason (call again from its index + 1 for the next one).

    opening: the fraction of the demonstrated opening h_t - h_g the hand arrives with (the
    optimiser's choice, the largest that keeps every link above the table); narrower ones follow
    while the open hand collides. A candidate's own demonstration (a library's merged ranking)
    gives its approach and closing fingers; the others take `demo`'s. motion: the scenario's
    MotionConfig."""
    t0 = time.perf_counter()
    rejected = []
    # Each demonstration's first max_candidates candidates are tried (of one demonstration's plan,
    # the first max_candidates): an infeasible type of a library gives way to the next type's
    # grasps, however many of its own rank above them.
    owners = [c[3] if len(c) > 3 else demo for c in candidates]
    reach = workcell.reach if cfg.reach_tolerance is not None else None
    if reach is not None and len(candidates):
        out = reach.outside(np.stack([np.asarray(c[0], float) for c in candidates]))
        beyond = out > cfg.reach_tolerance
    else:
        beyond = np.zeros(len(candidates), bool)
    within, seen = [], {}
    for own, far in zip(owners, beyond, strict=True):
        within.append(seen.get(id(own), 0))
        if not far:
            seen[id(own)] = within[-1] + 1
    for rank in range(start, len(candidates)):
        if within[rank] >= cfg.max_candidates:
            continue
        if beyond[rank]:
            rejected.append((rank, "unreachable (out of the arm's reach)"))
            continue
        candidate = candidates[rank]
        X_WH, q = candidate[0], candidate[1]
        first = candidate[2] if len(candidate) > 2 else cfg.openings[0]
        own = owners[rank]
        fingers = closing_fingers(own, kin.hand)
        X_pre, q_open = grasp_motion_of(own, kin.hand, kin, X_WH, q)
        # A hand opened as wide as the demonstration's may not fit where this grasp is (fingers
        # through the table under a low object): then it arrives less open.
        openings = [first, *(o for o in cfg.openings if abs(o - first) > 1e-9)]
        reason = None
        for opening in openings:
            q_arrive = kin.clamp((q + opening * (q_open - q))[None])[0]
            plan, why = _motion_for(workcell, cfg, motion, X_WH, q, X_pre, q_arrive, fingers, rng)
            # The candidate's own opening says why it failed; the others are fallbacks (wider ones
            # fail in the table under a low object, and their reason would hide the first).
            reason = reason or why
            if plan is not None or not why.startswith("collision (hand-"):
                break
        if plan is not None:
            return Refined(rank, plan, np.asarray(X_WH), rejected, time.perf_counter() - t0, float(opening))
        rejected.append((rank, reason))
    return Refined(None, None, None, rejected, time.perf_counter() - t0)


def plan_motion(workcell, motion: GraspMotion, cfg: RefineConfig, motion_cfg, restarts: int = 10):
    """Returns (JointPlan, q_arm_pre, q_arm_grasp) of a given motion (a demonstration's, the scripted
    grasp's) from its pre-grasp: the arm's inverse-kinematics knots at the grasp, the pre-grasp, the
    lift and along the approach, each keeping cfg.clearance from everything (the arm's own hand
    included), joined by trajectory.grasp_plan. Raises UnreachableError naming the pose that has no
    solution. motion_cfg: the scenario's MotionConfig. Unlike a planned candidate's (refine), nothing
    here is refused for a collision of the hand: the motion is given, and physics judges it."""
    hand = workcell.station.hand
    home = np.asarray(workcell.station.arm.home, float)
    # The arm must not touch its own hand (physics collides them), nor the table.
    clearance = cfg.clearance
    q_grasp, why = workcell.solve_arm_clear(
        motion.X_WH, motion.q_open, home, clearance, restarts, margin=cfg.arm_margin
    )
    if q_grasp is None:
        raise UnreachableError("grasp" + ("" if why == "unreachable" else f" ({why})"))
    q_pre, why = workcell.solve_arm_clear(motion.X_WH_pre, motion.q_open, q_grasp, clearance, restarts, near=True)
    if q_pre is None:
        raise UnreachableError("pre-grasp" + ("" if why == "unreachable" else f" ({why})"))
    # The lift keeps the wrist's orientation and raises its position.
    X_lift = np.array(motion.X_WH, float)
    X_lift[2, 3] += motion_cfg.lift_m
    q_hand = motion.q_open if motion.q_contact is None else motion.q_contact
    q_lift, why = workcell.solve_arm_clear(X_lift, q_hand, q_grasp, clearance, restarts, near=True)
    if q_lift is None:
        raise UnreachableError("lift" + ("" if why == "unreachable" else f" ({why})"))
    # The approach through wrist poses on the straight line between the pre-grasp and the grasp.
    approach = []
    if not np.allclose(motion.X_WH_pre, motion.X_WH):
        approach, why = workcell.solve_approach(
            motion.X_WH_pre, motion.X_WH, q_pre, q_grasp, motion.q_open, cfg.approach_samples, cfg.max_knot_step,
            restarts,
        )  # fmt: skip
        if why is not None:
            raise UnreachableError(f"approach ({why})")
    fingers = motion.fingers or list(hand.closing.fingers)
    plan = grasp_plan(
        [q_pre], approach, q_grasp, q_lift, motion.q_open, motion.q_contact, fingers, motion_cfg,
        workcell.velocity_limits, motion.closing_speed or hand.closing.speed,
    )  # fmt: skip
    return plan, q_pre, q_grasp
