"""Refinement of grasp candidates with Drake: arm inverse kinematics (and, later, collision queries)."""

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.inverse_kinematics import InverseKinematics
from pydrake.solvers import Solve


class ArmIK:
    """Inverse kinematics of the arm for a wrist pose, the hand's joints held at given values.

    Built on a continuous-time plant of the robot (from pipeline.scene.build_station with
    time_step 0), so the solution is valid for the simulation plant with the same models.
    """

    def __init__(self, station):
        self.station = station
        self.plant = station.plant
        self.context = self.plant.CreateDefaultContext()
        self.H = self.plant.GetBodyByName(station.hand.base_link, station.hand_model).body_frame()
        self.arm_joints = [self.plant.GetJointByName(n, station.arm_model) for n in station.arm.joints]
        self.hand_joints = {
            n: self.plant.GetJointByName(n, station.hand_model)
            for n in [*station.hand.actuated_joints, *(c.joint for c in station.hand.coupled_joints)]
        }

    def _arm_slice(self):
        return [j.position_start() for j in self.arm_joints]

    def solve(
        self,
        X_WH: RigidTransform,
        q_hand: np.ndarray,
        q_seed: np.ndarray,
        position_tolerance: float = 1e-4,
        angle_tolerance: float = 1e-3,
        restarts: int = 4,
        rng: np.random.Generator | None = None,
    ) -> np.ndarray | None:
        """Returns arm joints (n_arm,) that put the hand base at X_WH, or None when unreachable.

        q_hand: (n_actuated,) hand joints, held fixed (coupled joints follow); q_seed: (n_arm,) the
        first initial guess; further restarts start from random joints within limits.
        """
        plant = self.plant
        hand = self.station.hand
        ik = InverseKinematics(plant, self.context, with_joint_limits=True)
        q = ik.q()
        prog = ik.prog()
        p = X_WH.translation()
        ik.AddPositionConstraint(self.H, [0, 0, 0], plant.world_frame(), p - position_tolerance, p + position_tolerance)
        ik.AddOrientationConstraint(plant.world_frame(), X_WH.rotation(), self.H, RotationMatrix(), angle_tolerance)
        full = hand.joint_values(q_hand)
        q0 = plant.GetPositions(self.context).copy()
        for name, value in full.items():
            k = self.hand_joints[name].position_start()
            prog.AddBoundingBoxConstraint(value, value, q[k])
            q0[k] = value
        idx = self._arm_slice()
        rng = rng or np.random.default_rng(0)
        lower = np.array([j.position_lower_limits()[0] for j in self.arm_joints])
        upper = np.array([j.position_upper_limits()[0] for j in self.arm_joints])
        seeds = [np.asarray(q_seed, float)] + [rng.uniform(lower, upper) for _ in range(restarts)]
        for seed in seeds:
            q0[idx] = seed
            prog.SetInitialGuess(q, q0)
            result = Solve(prog)
            if result.is_success():
                return result.GetSolution(q)[idx]
        return None
