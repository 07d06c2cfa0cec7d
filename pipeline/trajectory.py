"""The robot's motion for a chosen grasp, in joint space: home -> pre-grasp (a collision-free path,
through a via point above the pre-grasp when the direct one is not), the demonstrated approach to
the grasp (solved at intermediate wrist poses so the hand moves along it), close until contact,
squeeze, lift, hold.

The arm's knots are inverse-kinematics solutions (pipeline.workcell.Workcell), splined by
shape-preserving cubics and timed so that no joint exceeds a fraction of its velocity limit between
knots. The hand follows its knots to the end of the approach; from there its closing controller
(pipeline.closing) closes each finger until contact stops it and then squeezes, by the ClosingPlan.
This module is the one place that lays out the knots and their timing.
"""

import dataclasses

import numpy as np
from pydrake.trajectories import PiecewisePolynomial
from scipy.spatial.transform import Rotation, Slerp


@dataclasses.dataclass
class MotionConfig:
    # Seconds at the start before the arm moves (the scene settles).
    settle_s: float = 0.3
    # Seconds the arm rests at the pre-grasp before the approach. A spline through the pre-grasp
    # carries the path from home's speed on into the approach and cuts the corner between them, so
    # that the hand executed near the pre-grasp is not the one the verification simulates (from rest
    # at the pre-grasp): measured on a herring tin standing on its long side (the dumpling power,
    # `demo --demo auto --seed 2`), the hand swept the tin over between 0.12 s before the pre-grasp
    # and 0.13 s after it, where the same plan executed from rest at the pre-grasp held it. At rest
    # there for the verification's settle (pipeline.verify), the motion from the pre-grasp on is the
    # one verified, to the knot. 0: no stop.
    pregrasp_rest_s: float = 0.2
    # Seconds of the approach from the pre-grasp to the grasp.
    approach_s: float = 1.0
    # Seconds of the closing stage at most (every finger closes until contact stops it, through the
    # arrival opening and on past the contact configuration: a plan's stage lasts as long as its
    # longest path to the contact configuration plus close_past rad takes at the closing speed) and
    # of the squeeze that follows it, a stage of its own.
    close_s: float = 2.0
    close_past: float = 0.6
    squeeze_s: float = 0.5
    # The lift of the wrist after the squeeze (m), its least duration (s), and the hold (s).
    lift_m: float = 0.25
    lift_s: float = 2.0
    hold_s: float = 2.0
    # The arm moves at most this fraction of its joint velocity limits between knots.
    velocity_fraction: float = 0.5


@dataclasses.dataclass
class GraspMotion:
    """What the robot does in one execution from the pre-grasp: approach, close, squeeze, lift, hold.

    X_WH_pre, X_WH: (4, 4) wrist poses at the pre-grasp and at the grasp; q_open: (n_actuated,) the
    hand at the pre-grasp and along the approach; q_contact: (n_actuated,) the planned contact
    configuration the fingers close through (None: from q_open along their flexion directions);
    fingers: the fingers that close until contact and squeeze (empty: every finger of the hand's
    closing section); closing_speed: rad/s (None: the hand's).
    """

    X_WH_pre: np.ndarray
    X_WH: np.ndarray
    q_open: np.ndarray
    q_contact: np.ndarray | None = None
    fingers: list[str] = dataclasses.field(default_factory=list)
    closing_speed: float | None = None


class UnreachableError(Exception):
    """A wrist pose of the motion has no inverse-kinematics solution for the arm."""


@dataclasses.dataclass
class ClosingPlan:
    """What the hand does from the end of the approach: which fingers close, and when.

    q_start: (n_actuated,) the hand when closing begins (the arrival pre-shape); q_contact:
    (n_actuated,) the planned contact configuration each finger goes through first (None: close
    from q_start along the flexion directions straight away, as a recording does); fingers: the
    names of the fingers that close on past q_contact and squeeze (the others go to q_contact and
    stay there).
    """

    q_start: np.ndarray
    q_contact: np.ndarray | None
    fingers: list[str]
    # Times (s): closing begins, the squeeze begins (the closing stage ends), the squeeze ends.
    t_close: float
    t_squeeze: float
    t_squeezed: float
    # Closing speed along the path (rad/s); None: the hand description's.
    speed: float | None = None


@dataclasses.dataclass
class JointPlan:
    """A robot motion in joint space: knots (t_s, arm joints (n_arm,), actuated hand joints
    (n_actuated,)) splined by shape-preserving cubics, the robot starting at the first knot. The hand
    follows its knots until the closing begins (closing.t_close) and its closing controller after.
    t_close: the closing begins; t_closed: the squeeze ends (the lift begins); t_lifted: the lift
    ends (the hold begins)."""

    knots: list
    t_close: float
    t_closed: float
    t_lifted: float
    closing: ClosingPlan | None = None
    # The index of the knot at the pre-grasp (the path from the start ends there), and of the knot the
    # approach departs from (the end of the rest at the pre-grasp; i_pre where there is none).
    i_pre: int = 0
    i_depart: int | None = None

    @property
    def depart(self) -> int:
        return self.i_pre if self.i_depart is None else self.i_depart

    @property
    def duration(self) -> float:
        return float(self.knots[-1][0])


def spline(times, q_knots):
    """The path through knots (n_times,) x (n_times, n_joints) as the robot's drives follow it: a
    shape-preserving cubic per joint with zero end velocities (a PiecewisePolynomial of
    (n_joints, 1) values). The simulation tracks this spline, and the refinement checks it."""
    return PiecewisePolynomial.CubicShapePreserving(
        np.asarray(times, float), np.asarray(q_knots, float).T, zero_end_point_derivatives=True
    )


def distinct_knots(knots: list) -> list:
    """The knots without repeats in time (a phase of zero length leaves no knot of its own)."""
    return [k for i, k in enumerate(knots) if i == 0 or k[0] > knots[i - 1][0] + 1e-9]


def arm_path(plan: "JointPlan", t0: float, t1: float, samples: int) -> np.ndarray:
    """Returns (samples, n_arm) arm joints along the plan's spline between times t0 and t1."""
    knots = distinct_knots(plan.knots)
    traj = spline([k[0] for k in knots], [k[1] for k in knots])
    return np.array([traj.value(t)[:, 0] for t in np.linspace(t0, t1, samples)])


def segment_time(q_a, q_b, velocity_limits: np.ndarray, fraction: float, minimum: float = 0.5) -> float:
    """Seconds for the arm to move q_a -> q_b at `fraction` of its joint velocity limits (n_arm,) (the
    spline's peak speed is about 1.5 times its mean)."""
    return max(minimum, 1.5 * float(np.max(np.abs(np.asarray(q_b) - q_a) / (fraction * velocity_limits))))


def grasp_plan(
    way: list,
    approach: list,
    q_grasp: np.ndarray,
    q_lift: np.ndarray,
    q_open: np.ndarray,
    q_contact: np.ndarray | None,
    fingers: list[str],
    cfg: MotionConfig,
    velocity_limits: np.ndarray,
    closing_speed: float | None = None,
) -> JointPlan:
    """Returns the JointPlan of a grasp: the arm along `way` ([start, ..., pre-grasp] arm joints; the
    robot starts at way[0]), then through `approach` (arm joints at wrist poses between the pre-grasp
    and the grasp) to q_grasp in approach_s, the hand open at q_open (n_actuated,) all the way; then
    the closing stage and the squeeze with the arm still, the lift to q_lift and the hold."""
    t = cfg.settle_s
    knots = [(0.0, way[0], q_open), (t, way[0], q_open)]
    for a, b in zip(way[:-1], way[1:], strict=True):
        t += segment_time(a, b, velocity_limits, cfg.velocity_fraction)
        knots.append((t, b, q_open))
    i_pre = len(knots) - 1
    if cfg.pregrasp_rest_s > 0:
        t += cfg.pregrasp_rest_s
        knots.append((t, way[-1], q_open))
    i_depart = len(knots) - 1
    step = cfg.approach_s / (len(approach) + 1)
    prev = way[-1]
    for q_k in [*approach, q_grasp]:
        t += segment_time(prev, q_k, velocity_limits, cfg.velocity_fraction, minimum=step)
        knots.append((t, q_k, q_open))
        prev = q_k
    t_close = t
    close_s = cfg.close_s
    if q_contact is not None and closing_speed is not None:
        longest = float(np.max(np.abs(np.asarray(q_contact) - q_open), initial=0.0)) * np.sqrt(3)
        close_s = min(cfg.close_s, 0.1 + (longest + cfg.close_past) / closing_speed)
    t_squeeze = t_close + close_s
    t_squeezed = t_squeeze + cfg.squeeze_s
    # From t_close the hand's set-points come from its closing controller; these knot values only
    # keep the spline's shape.
    knots.append((t_squeezed, q_grasp, q_open))
    t = t_squeezed + max(cfg.lift_s, segment_time(q_grasp, q_lift, velocity_limits, cfg.velocity_fraction))
    knots.append((t, q_lift, q_open))
    t_lifted = t
    knots.append((t + cfg.hold_s, q_lift, q_open))
    closing = ClosingPlan(
        q_start=np.asarray(q_open, float),
        q_contact=None if q_contact is None else np.asarray(q_contact, float),
        fingers=list(fingers),
        t_close=t_close,
        t_squeeze=t_squeeze,
        t_squeezed=t_squeezed,
        speed=closing_speed,
    )
    return JointPlan(
        knots=knots, t_close=t_close, t_closed=t_squeezed, t_lifted=t_lifted, closing=closing, i_pre=i_pre,
        i_depart=i_depart,
    )  # fmt: skip


def from_pregrasp(plan: JointPlan, hold_s: float, settle_s: float = 0.2, lift: tuple | None = None) -> JointPlan:
    """Returns the plan starting at its pre-grasp (after settle_s at rest there), ending hold_s after
    the lift: the part of a grasp that involves the object. lift: (fraction, seconds), a shorter lift
    (the arm's joints that far from the grasp's towards the lift's, in that time). Where the plan
    rests at the pre-grasp, settle_s replaces that rest: from the departure on the two are the same
    spline (a shape-preserving cubic's segment depends on its neighbouring knots only, and both
    leave the pre-grasp at rest)."""
    shift = plan.knots[plan.depart][0] - settle_s
    t_pre, q_arm, q_hand = plan.knots[plan.depart]
    knots = [(0.0, q_arm, q_hand)] + [(t - shift, a, h) for t, a, h in plan.knots[plan.depart :]]
    t_lifted = plan.t_lifted - shift
    if lift is not None:
        fraction, seconds = lift
        t_closed = plan.t_closed - shift
        q_grasp, q_lift = knots[-3][1], knots[-2][1]
        t_lifted = t_closed + seconds
        knots[-2] = (t_lifted, q_grasp + fraction * (q_lift - q_grasp), knots[-2][2])
    knots[-1] = (t_lifted + hold_s, knots[-2][1], knots[-1][2])
    closing = None
    if plan.closing is not None:
        c = plan.closing
        closing = dataclasses.replace(
            c, t_close=c.t_close - shift, t_squeeze=c.t_squeeze - shift, t_squeezed=c.t_squeezed - shift
        )
    return JointPlan(
        knots=knots,
        t_close=plan.t_close - shift,
        t_closed=plan.t_closed - shift,
        t_lifted=t_lifted,
        closing=closing,
        i_pre=1,
    )


def interpolate_poses(X_a: np.ndarray, X_b: np.ndarray, n: int) -> list[np.ndarray]:
    """Returns n poses (4, 4) strictly between X_a and X_b: positions on the line, rotations by slerp."""
    s = np.linspace(0.0, 1.0, n + 2)[1:-1]
    slerp = Slerp([0.0, 1.0], Rotation.from_matrix(np.stack([X_a[:3, :3], X_b[:3, :3]])))
    out = []
    for t, R in zip(s, slerp(s).as_matrix(), strict=True):
        X = np.eye(4)
        X[:3, :3] = R
        X[:3, 3] = (1 - t) * X_a[:3, 3] + t * X_b[:3, 3]
        out.append(X)
    return out


def path_violation(
    workcell, q_a, q_b, q_hand, samples: int, clearance: float, graze: float = 0.0, table: float = 0.0
) -> str | None:
    """None when the straight joint-space path q_a -> q_b (hand at q_hand) is clear at `samples`
    points (the arm by `clearance`; the hand may graze the object by `graze` and the table by
    `table`, m, as at the pre-grasp it ends at); else the first collision found."""
    for t in np.linspace(0.0, 1.0, samples):
        why = workcell.violation((1 - t) * q_a + t * q_b, q_hand, clearance, graze, table)
        if why is not None:
            return why
    return None
