"""Executing a given motion rather than a planned candidate: a demonstration's (recording it,
replaying it) and the scripted grasp that proves the models. The arm's knots come from
refine.plan_motion, the execution from simulate.execute_plan: simulate itself only executes joint
plans."""

import dataclasses

import numpy as np
from pydrake.math import RigidTransform

from pipeline.errors import UserError
from pipeline.hand import load_hand
from pipeline.objects.sdf import cylinder_sdf
from pipeline.poses import pose_to_transform
from pipeline.refine import plan_motion
from pipeline.simulate import Execution, LiftResult, execute_plan
from pipeline.trajectory import GraspMotion, UnreachableError
from pipeline.workcell import Workcell


def execute_grasp(
    scenario, object_model: str, X_WO: np.ndarray, motion: GraspMotion, meshcat=None, record: bool = True, **kwargs
) -> Execution:
    """Executes a grasp from its pre-grasp in simulation, judged by physics: the object is a free body
    on the table. The robot starts at the pre-grasp.

    object_model: SDF file, package:// URL or SDF text of the object; X_WO (4, 4) its initial pose.
    The arm follows inverse-kinematics solutions of the motion's wrist poses (and of the grasp pose
    raised by the lift), splined in joint space. Raises UnreachableError when a pose has no solution.
    kwargs go to execute_plan.
    """
    workcell = Workcell(scenario, object_model, X_WO)
    plan, q_pre, q_grasp = plan_motion(workcell, motion, scenario.refine, scenario.motion)
    execution = execute_plan(scenario, object_model, X_WO, plan, meshcat, record, **kwargs)
    execution.q_arm_pre, execution.q_arm_grasp = q_pre, q_grasp
    return execution


def run_scripted_grasp(scenario, meshcat=None, record: bool = True) -> LiftResult:
    """Closes the hand on the scenario's cylinder and lifts it with the arm.

    The wrist pose and the contact configuration the fingers close through come from
    scenario.scripted_grasp; the hand starts open around the cylinder (no approach) and its closing
    controller closes every finger until contact, then squeezes.
    """
    cfg = scenario.scripted_grasp
    hand = load_hand(scenario.hand)
    q_open = hand.preshape_vector()
    q_contact = q_open.copy()
    for name, value in cfg.closed.items():
        if name not in hand.actuated_joints:
            raise UserError(f"scripted_grasp.closed: unknown joint '{name}' of hand {hand.id}")
        q_contact[hand.actuated_joints.index(name)] = value
    X_WH = pose_to_transform(cfg.X_WH).GetAsMatrix4()
    motion = GraspMotion(X_WH_pre=X_WH, X_WH=X_WH, q_open=q_open, q_contact=q_contact)
    sdf = cylinder_sdf("cylinder", cfg.object_radius, cfg.object_height, cfg.object_mass)
    X_WO = RigidTransform([*cfg.object_xy, cfg.object_height / 2]).GetAsMatrix4()
    scripted = dataclasses.replace(scenario, motion=dataclasses.replace(scenario.motion, approach_s=0.0))
    try:
        execution = execute_grasp(scripted, sdf, X_WO, motion, meshcat, record)
    except UnreachableError as e:
        raise UserError(f"the {e} wrist pose of the scripted grasp is out of the arm's reach") from None
    return execution.result
