"""Execution in Drake simulation: a discrete MultibodyPlant (SAP), the robot under in-plant PD drives.

Only physics decides the outcome: the object is a free body that rests on the table; the hand closes
on it and the arm lifts; nothing is welded or teleported. This module is the only one that builds a
Simulator.
"""

import dataclasses
import time

import numpy as np
from pydrake.math import RigidTransform
from pydrake.systems.analysis import Simulator
from pydrake.systems.primitives import TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from pipeline.errors import UserError
from pipeline.hand import load_hand
from pipeline.objects import cylinder_sdf
from pipeline.scenario import Scenario
from pipeline.scene import actuated_order, build_station, pose_to_transform


@dataclasses.dataclass
class LiftResult:
    """What the physics did to the object in one execution."""

    # Height of the object's centre above its start after the hold, metres.
    lift_m: float
    # Names of the fingers touching the object at the end.
    fingers_in_contact: list[str]
    # Whether the object was lifted at least `success_height_m` and at least two fingers touch it.
    success: bool
    # Wall-clock seconds of the simulation and simulated seconds.
    wall_s: float
    sim_s: float
    # Object height above its start at each sample time (t_s, z_m), for reports.
    height_trace: list[tuple[float, float]] = dataclasses.field(default_factory=list)
    # A standalone Meshcat HTML replay, when recorded.
    html: str | None = None
    # None on success; "slipped in lift" or "dropped in hold" otherwise.
    failure_mode: str | None = None


def fingers_touching(plant, plant_context, hand, object_body) -> list[str]:
    """Returns the names of the hand's fingers (description order) with a link in contact with object_body."""
    results = plant.get_contact_results_output_port().Eval(plant_context)
    touching = set()
    for i in range(results.num_point_pair_contacts()):
        info = results.point_pair_contact_info(i)
        a, b = info.bodyA_index(), info.bodyB_index()
        if object_body.index() in (a, b):
            other = b if a == object_body.index() else a
            touching.add(plant.get_body(other).name())
    return [f.name for f in hand.fingers if any(link in touching for link in f.links)]


def _desired_state_source(builder, plant, model, times, q_knots, joint_names):
    """Connects a TrajectorySource of [q; v] through the knots to `model`'s desired-state port."""
    order = actuated_order(plant, model)
    perm = [joint_names.index(n) for n in order]
    knots = np.asarray(q_knots)[:, perm].T  # (n_act, n_times)
    traj = PiecewisePolynomial.CubicShapePreserving(times, knots, zero_end_point_derivatives=True)
    source = builder.AddSystem(TrajectorySource(traj, output_derivative_order=1))
    builder.Connect(source.get_output_port(), plant.get_desired_state_input_port(model))
    return traj


@dataclasses.dataclass
class GraspMotion:
    """What the robot does in one execution: pre-grasp, approach, close, lift, hold.

    X_WH_pre, X_WH: (4, 4) wrist poses at the pre-grasp and at the grasp; q_open: (n_actuated,) the
    hand at the pre-grasp and along the approach; q_closed: (n_actuated,) what the drives close
    towards (past first contact, so they squeeze).
    """

    X_WH_pre: np.ndarray
    X_WH: np.ndarray
    q_open: np.ndarray
    q_closed: np.ndarray
    settle_s: float = 0.3
    approach_s: float = 1.0
    close_s: float = 1.0
    lift_s: float = 2.0
    hold_s: float = 2.0
    lift_m: float = 0.25


@dataclasses.dataclass
class Execution:
    """The outcome of an execution, with a trace of the hand for recording demonstrations."""

    result: LiftResult
    # Samples during the closing: time (s), actuated hand joints (n_actuated,), fingers touching,
    # and the object's and the hand base's actual poses X_WO, X_WH (4, 4).
    closing_trace: list = dataclasses.field(default_factory=list)
    # Arm joints at the pre-grasp and at the grasp, from inverse kinematics.
    q_arm_pre: np.ndarray | None = None
    q_arm_grasp: np.ndarray | None = None


class UnreachableError(Exception):
    """A wrist pose of the motion has no inverse-kinematics solution for the arm."""


def execute_grasp(
    scenario: Scenario,
    object_model: str,
    X_WO: np.ndarray,
    motion: GraspMotion,
    meshcat=None,
    record: bool = True,
    success_height_m: float = 0.20,
    closing_dt: float = 0.02,
) -> Execution:
    """Executes a grasp in simulation, judged by physics: the object is a free body on the table.

    object_model: SDF file, package:// URL or SDF text of the object; X_WO (4, 4) its initial pose.
    The arm follows inverse-kinematics solutions of the motion's wrist poses (and of the grasp pose
    raised by lift_m), splined in joint space. Raises UnreachableError when a pose has no solution.
    """
    from pipeline.refine import Workcell

    workcell = Workcell(scenario, object_model, X_WO)
    home = np.asarray(workcell.station.arm.home, float)
    q_grasp = workcell.solve_ik(motion.X_WH, motion.q_open, home, None)
    if q_grasp is None:
        raise UnreachableError("grasp")
    q_pre = workcell.solve_ik(motion.X_WH_pre, motion.q_open, q_grasp, None)
    if q_pre is None:
        raise UnreachableError("pre-grasp")
    # The lift keeps the wrist's orientation and raises its position.
    X_lift = np.array(motion.X_WH, float)
    X_lift[2, 3] += motion.lift_m
    q_lift = workcell.solve_ik(X_lift, motion.q_closed, q_grasp, None)
    if q_lift is None:
        raise UnreachableError("lift")

    t_app = motion.settle_s
    t_close = t_app + motion.approach_s
    t_closed = t_close + motion.close_s
    t_lifted = t_closed + motion.lift_s
    t_end = t_lifted + motion.hold_s
    q_o, q_c = motion.q_open, motion.q_closed
    knots = [
        (0.0, q_pre, q_o),
        (t_app, q_pre, q_o),
        (t_close, q_grasp, q_o),
        (t_closed, q_grasp, q_c),
        (t_lifted, q_lift, q_c),
        (t_end, q_lift, q_c),
    ]
    plan = JointPlan(knots=knots, t_close=t_close, t_closed=t_closed, t_lifted=t_lifted)
    execution = execute_plan(scenario, object_model, X_WO, plan, meshcat, record, success_height_m, closing_dt)
    execution.q_arm_pre, execution.q_arm_grasp = q_pre, q_grasp
    return execution


@dataclasses.dataclass
class JointPlan:
    """A robot motion in joint space: knots (t_s, arm joints (n_arm,), actuated hand joints
    (n_actuated,)) splined by shape-preserving cubics, the robot starting at the first knot; the
    times at which the hand starts and ends closing and the lift ends (for the trace and the
    failure modes)."""

    knots: list
    t_close: float
    t_closed: float
    t_lifted: float

    @property
    def duration(self) -> float:
        return float(self.knots[-1][0])


def execute_plan(
    scenario: Scenario,
    object_model: str,
    X_WO: np.ndarray,
    plan: JointPlan,
    meshcat=None,
    record: bool = True,
    success_height_m: float = 0.20,
    closing_dt: float = 0.02,
) -> Execution:
    """Simulates a joint-space plan on a free object resting at X_WO (4, 4); physics decides.

    object_model: SDF file, package:// URL or SDF text of the object.
    """
    station = build_station(scenario, objects={"object": (object_model, RigidTransform(X_WO))})
    plant, builder = station.plant, station.builder
    hand = station.hand
    # A phase of zero length (no approach, say) leaves no knot of its own.
    knots = [k for i, k in enumerate(plan.knots) if i == 0 or k[0] > plan.knots[i - 1][0] + 1e-9]
    times = [k[0] for k in knots]
    t_close, t_closed, t_end = plan.t_close, plan.t_closed, plan.duration
    _desired_state_source(builder, plant, station.arm_model, times, [k[1] for k in knots], station.arm.joints)
    _desired_state_source(builder, plant, station.hand_model, times, [k[2] for k in knots], hand.actuated_joints)
    visualizer = None
    if meshcat is not None:
        from pipeline.visualise import add_visualizer

        visualizer = add_visualizer(builder, station.scene_graph, meshcat)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    plant.SetPositions(plant_context, station.arm_model, knots[0][1])
    plant.SetPositions(plant_context, station.hand_model, _hand_positions(plant, station, knots[0][2]))
    body = plant.get_body(plant.GetBodyIndices(station.objects["object"])[0])
    z0 = plant.EvalBodyPoseInWorld(plant_context, body).translation()[2]
    hand_joints = [plant.GetJointByName(n, station.hand_model) for n in hand.actuated_joints]
    palm = plant.GetBodyByName(hand.base_link, station.hand_model)
    if visualizer is not None and record:
        visualizer.StartRecording()
    simulator.Initialize()
    trace, closing = [], []
    t0 = time.perf_counter()
    sample_times = np.unique(
        np.r_[
            np.arange(0.25, t_end + 1e-9, 0.25), np.arange(t_close, t_closed + 1e-9, closing_dt), plan.t_lifted, t_end
        ].round(6)
    )
    lifted_z = None
    for t in sample_times:
        simulator.AdvanceTo(float(t))
        z = float(plant.EvalBodyPoseInWorld(plant_context, body).translation()[2] - z0)
        if t_close - 1e-9 <= t <= t_closed + 1e-9:
            q_now = np.array([j.get_angle(plant_context) for j in hand_joints])
            X_WO_now = plant.EvalBodyPoseInWorld(plant_context, body).GetAsMatrix4()
            X_WH_now = plant.EvalBodyPoseInWorld(plant_context, palm).GetAsMatrix4()
            touching = fingers_touching(plant, plant_context, hand, body)
            closing.append((float(t), q_now, touching, X_WO_now, X_WH_now))
        if abs(t - plan.t_lifted) < 1e-6:
            lifted_z = z
        if abs(t / 0.25 - round(t / 0.25)) < 1e-6 or abs(t - t_end) < 1e-6:
            trace.append((float(t), z))
    wall = time.perf_counter() - t0
    lift = trace[-1][1]
    fingers = fingers_touching(plant, plant_context, hand, body)
    html = None
    if visualizer is not None:
        if record:
            visualizer.StopRecording()
            visualizer.PublishRecording()
        else:
            diagram.ForcedPublish(context)
        html = meshcat.StaticHtml()
    success = bool(lift >= success_height_m and len(fingers) >= 2)
    failure = None
    if not success:
        # The lift ends with the object up (within 5 cm of the commanded lift) and the hold drops it,
        # or it never came up with the hand.
        failure = "dropped in hold" if lifted_z is not None and lifted_z >= success_height_m else "slipped in lift"
    result = LiftResult(
        lift_m=lift,
        fingers_in_contact=fingers,
        success=success,
        wall_s=wall,
        sim_s=t_end,
        height_trace=trace,
        html=html,
        failure_mode=failure,
    )
    return Execution(result=result, closing_trace=closing)


def run_scripted_grasp(
    scenario: Scenario, meshcat=None, record: bool = True, success_height_m: float = 0.20
) -> LiftResult:
    """Closes the hand on the scenario's cylinder by hand-chosen joint values and lifts it with the arm.

    The wrist pose and the closed joint values come from scenario.scripted_grasp; the hand starts
    open around the cylinder (no approach).
    """
    cfg = scenario.scripted_grasp
    hand = load_hand(scenario.hand)
    q_open = hand.preshape_vector()
    q_closed = q_open.copy()
    for name, value in cfg.closed.items():
        if name not in hand.actuated_joints:
            raise UserError(f"scripted_grasp.closed: unknown joint '{name}' of hand {hand.id}")
        q_closed[hand.actuated_joints.index(name)] = value
    X_WH = pose_to_transform(cfg.X_WH).GetAsMatrix4()
    motion = GraspMotion(
        X_WH_pre=X_WH,
        X_WH=X_WH,
        q_open=q_open,
        q_closed=q_closed,
        settle_s=cfg.settle_s,
        approach_s=0.0,
        close_s=cfg.close_s,
        lift_s=cfg.lift_s,
        hold_s=cfg.hold_s,
        lift_m=cfg.lift_m,
    )
    sdf = cylinder_sdf("cylinder", cfg.object_radius, cfg.object_height, cfg.object_mass)
    X_WO = RigidTransform([*cfg.object_xy, cfg.object_height / 2]).GetAsMatrix4()
    try:
        execution = execute_grasp(scenario, sdf, X_WO, motion, meshcat, record, success_height_m)
    except UnreachableError as e:
        raise UserError(f"the {e} wrist pose of the scripted grasp is out of the arm's reach") from None
    return execution.result


def _hand_positions(plant, station, q_act: np.ndarray) -> np.ndarray:
    """Returns the hand model's position vector for actuated values q_act, coupled joints following."""
    hand = station.hand
    context = plant.CreateDefaultContext()
    for name, value in hand.joint_values(q_act).items():
        plant.GetJointByName(name, station.hand_model).set_angle(context, value)
    return plant.GetPositions(context, station.hand_model)


def settle_object(scenario: Scenario, model, X_WO: np.ndarray, duration: float = 1.0) -> np.ndarray:
    """Returns X_WO (4, 4) of the object after `duration` s resting on the table from pose X_WO.

    A plant of the table and the object alone, with the scenario's contact model and friction.
    """
    from pydrake.multibody.plant import AddMultibodyPlant
    from pydrake.systems.framework import DiagramBuilder

    from pipeline.paths import make_parser
    from pipeline.scene import set_friction

    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(scenario.simulation.plant, builder)
    parser = make_parser(plant)
    (table,) = parser.AddModels(url="package://grasp_transfer_sdf/table.sdf")
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("table_top", table))
    (instance,) = parser.AddModels(str(model.sdf_path))
    set_friction(plant, scene_graph, table, scenario.simulation.table_friction)
    set_friction(plant, scene_graph, instance, scenario.simulation.object_friction)
    plant.Finalize()
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    body = plant.get_body(plant.GetBodyIndices(instance)[0])
    plant.SetFreeBodyPose(context, body, RigidTransform(np.asarray(X_WO)))
    simulator.AdvanceTo(duration)
    return plant.EvalBodyPoseInWorld(context, body).GetAsMatrix4()
