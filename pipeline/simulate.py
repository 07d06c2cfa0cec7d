"""Execution in Drake simulation: a discrete MultibodyPlant (SAP), the robot under in-plant PD drives.

Only physics decides the outcome: the object is a free body that rests on the table; the hand closes
on it and the arm lifts; nothing is welded or teleported. This module is the only one that builds a
Simulator.
"""

import dataclasses
import time

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlantConfig
from pydrake.systems.analysis import Simulator
from pydrake.systems.primitives import TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from pipeline.errors import UserError
from pipeline.objects import cylinder_sdf
from pipeline.refine import ArmIK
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


def run_scripted_grasp(
    scenario: Scenario, meshcat=None, record: bool = True, success_height_m: float = 0.20
) -> LiftResult:
    """Closes the hand on the scenario's cylinder by hand-chosen joint values and lifts it with the arm.

    The wrist pose and the closed joint values come from scenario.scripted_grasp; the arm joints come
    from inverse kinematics of that wrist pose and of the pose lifted by lift_m.
    """
    cfg = scenario.scripted_grasp
    h = cfg.object_height
    X_WO = RigidTransform([*cfg.object_xy, h / 2])
    sdf = cylinder_sdf("cylinder", cfg.object_radius, h, cfg.object_mass)

    # Kinematics on a continuous plant of the same models, without the object.
    ik_station = build_station(scenario, plant_config=MultibodyPlantConfig(time_step=0.0))
    hand = ik_station.hand
    ik = ArmIK(ik_station)
    q_open = hand.preshape_vector()
    q_closed = q_open.copy()
    for name, value in cfg.closed.items():
        if name not in hand.actuated_joints:
            raise UserError(f"scripted_grasp.closed: unknown joint '{name}' of hand {hand.id}")
        q_closed[hand.actuated_joints.index(name)] = value
    X_WH = pose_to_transform(cfg.X_WH)
    home = np.asarray(ik_station.arm.home)
    q_grasp = ik.solve(X_WH, q_open, home)
    if q_grasp is None:
        raise UserError(f"scripted_grasp.X_WH {cfg.X_WH.xyz} is out of the arm's reach")
    # The lift keeps the wrist's orientation and raises its position.
    X_WH_lift = RigidTransform(X_WH.rotation(), X_WH.translation() + [0, 0, cfg.lift_m])
    q_lift = ik.solve(X_WH_lift, q_open, q_grasp)
    if q_lift is None:
        raise UserError("the lifted wrist pose of the scripted grasp is out of the arm's reach")

    station = build_station(scenario, objects={"object": (sdf, X_WO)})
    plant, builder = station.plant, station.builder
    t_close = cfg.settle_s
    t_closed = t_close + cfg.close_s
    t_lifted = t_closed + cfg.lift_s
    t_end = t_lifted + cfg.hold_s
    times = [0.0, t_close, t_closed, t_lifted, t_end]
    _desired_state_source(
        builder, plant, station.arm_model, times, [q_grasp, q_grasp, q_grasp, q_lift, q_lift], station.arm.joints
    )
    _desired_state_source(
        builder, plant, station.hand_model, times, [q_open, q_open, q_closed, q_closed, q_closed], hand.actuated_joints
    )
    visualizer = None
    if meshcat is not None:
        from pipeline.visualise import add_visualizer

        visualizer = add_visualizer(builder, station.scene_graph, meshcat)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    plant.SetPositions(plant_context, station.arm_model, q_grasp)
    hand_positions = _hand_positions(plant, station, q_open)
    plant.SetPositions(plant_context, station.hand_model, hand_positions)
    body = plant.get_body(plant.GetBodyIndices(station.objects["object"])[0])
    z0 = plant.EvalBodyPoseInWorld(plant_context, body).translation()[2]
    if visualizer is not None and record:
        visualizer.StartRecording()
    simulator.Initialize()
    trace = []
    t0 = time.perf_counter()
    for t in np.arange(0.25, t_end + 1e-9, 0.25):
        simulator.AdvanceTo(float(t))
        trace.append((float(t), float(plant.EvalBodyPoseInWorld(plant_context, body).translation()[2] - z0)))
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
    return LiftResult(
        lift_m=lift,
        fingers_in_contact=fingers,
        success=bool(lift >= success_height_m and len(fingers) >= 2),
        wall_s=wall,
        sim_s=t_end,
        height_trace=trace,
        html=html,
    )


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
