"""The robot's motion for a chosen grasp, in joint space: home -> pre-grasp (a collision-free path,
through a via point above the pre-grasp when the direct one is not), the demonstrated approach to
the grasp (solved at intermediate wrist poses so the hand moves along it), close with a squeeze,
lift, hold.

Every knot is an inverse-kinematics solution of pipeline.refine.Workcell; the knots are splined by
shape-preserving cubics (pipeline.simulate.JointPlan), timed so that no joint exceeds a fraction of
its velocity limit between knots.
"""

import numpy as np
from scipy.spatial.transform import Rotation, Slerp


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


def segment_time(workcell, q_a, q_b, fraction: float, minimum: float = 0.5) -> float:
    """Seconds for the arm to move q_a -> q_b at `fraction` of its joint velocity limits (the
    spline's peak speed is about 1.5 times its mean)."""
    limits = np.array([j.velocity_upper_limits()[0] for j in workcell.arm_joints])
    return max(minimum, 1.5 * float(np.max(np.abs(np.asarray(q_b) - q_a) / (fraction * limits))))
