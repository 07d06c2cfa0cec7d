"""The judge of a grasp: the physics a trial draws for itself and the rules that name its outcome.

Nothing before execution sees what is drawn here: the planner, the refinement and any simulated
check of a candidate see only what a robot would perceive (the cloud, the pose it observed, nominal
mass and friction); the judge draws the object's true friction and mass per trial from stated
ranges (shared/reference/evaluation-protocol.md: mu 0.5-1.0 for household objects), and after the
lift and hold, the field's disturbance test (DexGraspBench: a force of 10 m_object newtons along
+-x, +-y, +-z in turn, 2 s each; survived when the object moved less than 10 cm).
"""

import dataclasses

import numpy as np


@dataclasses.dataclass
class EvaluationConfig:
    # Localisation error of the planner's view of the object: a random offset of this many mm and a
    # turn of this many degrees (each in a random direction), as the paper's real trials had.
    pose_noise_mm: float = 2.0
    pose_noise_deg: float = 2.0
    # The judge's physics, drawn per trial, uniformly: the object's Coulomb friction and a factor on
    # its nominal mass (and inertia). The planner knows neither.
    object_friction: list[float] = dataclasses.field(default_factory=lambda: [0.5, 1.0])
    object_mass_scale: list[float] = dataclasses.field(default_factory=lambda: [0.8, 1.25])
    # Success: after the hold the object's centre is at least this high above its start (m) ...
    success_height_m: float = 0.20
    # ... and at least this many fingers touch it.
    min_fingers: int = 2
    # A finger grips when it presses the object with at least this normal force after the squeeze (N);
    # fewer than min_fingers gripping: "closed on nothing".
    grip_force_n: float = 1.0
    # The object moved more than this (m) before the squeeze: "pushed away"; during the squeeze
    # (the fingers' forces did not balance and pressed it out of the hand): "squeezed out".
    pushed_away_m: float = 0.02
    # The object's frame this far below the table top (m) before the hold ended: it left the table
    # (the world has no floor, so it would fall on for the rest of the trial): "knocked off the
    # table", the trial ends there and its lift is where the object was then.
    off_table_m: float = 0.1
    # The disturbance test after the hold: a force of disturbance_accel * mass (N) along +x, -x, +y,
    # -y, +z, -z in turn, disturbance_s each; survived when the object moved less than
    # disturbance_max_m over it. 0 s: no test.
    disturbance_accel: float = 10.0
    disturbance_s: float = 2.0
    disturbance_max_m: float = 0.10


DISTURBANCE_DIRECTIONS = np.array([[1.0, 0, 0], [-1.0, 0, 0], [0, 1.0, 0], [0, -1.0, 0], [0, 0, 1.0], [0, 0, -1.0]])


@dataclasses.dataclass
class Physics:
    """The object's physics in one execution: Coulomb friction and a factor on its nominal mass."""

    object_friction: float
    mass_scale: float = 1.0


def pose_change(X_a: np.ndarray, X_b: np.ndarray) -> tuple[float, float]:
    """(translation m, rotation deg) from pose X_a to X_b (4, 4): how far an object moved."""
    R = X_a[:3, :3].T @ X_b[:3, :3]
    angle = np.degrees(np.arccos(np.clip((np.trace(R) - 1) / 2, -1.0, 1.0)))
    return float(np.linalg.norm(X_b[:3, 3] - X_a[:3, 3])), float(angle)


def draw_physics(config: EvaluationConfig, rng: np.random.Generator) -> Physics:
    """Returns the judge's physics for one trial, drawn from the configured ranges."""
    lo, hi = config.object_friction
    m_lo, m_hi = config.object_mass_scale
    return Physics(object_friction=float(rng.uniform(lo, hi)), mass_scale=float(rng.uniform(m_lo, m_hi)))


def failure_mode(
    config: EvaluationConfig,
    lift_m: float,
    lifted_m: float | None,
    fingers_touching: int,
    gripping: int,
    pushed_m: float,
    off_table: bool = False,
    squeezed_m: float = 0.0,
) -> str | None:
    """Returns None for a success, else the name of what went wrong.

    lift_m: the object's height above its start after the hold; lifted_m: at the end of the lift
    (None if the execution did not get there); fingers_touching: fingers touching it at the end;
    gripping: fingers pressing it with at least grip_force_n after the squeeze; pushed_m: how far it
    moved before the squeeze; off_table: it fell off the table before the hold ended; squeezed_m: how
    far it moved during the squeeze (the fingers pressed it out of the hand: their forces did not
    balance).
    """
    if off_table:
        return "knocked off the table"
    if lift_m >= config.success_height_m and fingers_touching >= config.min_fingers:
        return None
    if gripping < config.min_fingers:
        if pushed_m > config.pushed_away_m:
            return "pushed away"
        return "squeezed out" if squeezed_m > config.pushed_away_m else "closed on nothing"
    if lifted_m is not None and lifted_m >= config.success_height_m:
        return "dropped in hold"
    return "slipped in lift"
