"""Execution in Drake simulation: a discrete MultibodyPlant (SAP), the robot under in-plant PD drives.

Only physics decides the outcome: the object is a free body that rests on the table; the hand closes
on it (pipeline.closing: until contact, then a squeeze) and the arm lifts; nothing is welded or
teleported. The judge's rules and the physics it draws per trial are pipeline.judge's. This module is
the only one that builds a Simulator.
"""

import dataclasses
import time

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.multibody.tree import SpatialInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import LeafSystem
from pydrake.systems.primitives import TrajectorySource

from pipeline.closing import HandCloser
from pipeline.judge import DISTURBANCE_DIRECTIONS, EvaluationConfig, Physics, failure_mode, pose_change
from pipeline.meshcat_server import add_visualizer
from pipeline.scene import actuated_order, build_station
from pipeline.trajectory import JointPlan, distinct_knots, spline


@dataclasses.dataclass
class LiftResult:
    """What the physics did to the object in one execution."""

    # Height of the object's centre above its start after the hold, metres.
    lift_m: float
    # Names of the fingers touching the object at the end of the hold.
    fingers_in_contact: list[str]
    # Whether the object was lifted at least the judge's success height and enough fingers touch it.
    success: bool
    # Wall-clock seconds of the simulation and simulated seconds.
    wall_s: float
    sim_s: float
    # Object height above its start at each sample time (t_s, z_m), for reports.
    height_trace: list[tuple[float, float]] = dataclasses.field(default_factory=list)
    # A standalone Meshcat HTML replay, when recorded.
    html: str | None = None
    # None on success; else pipeline.judge.failure_mode's name.
    failure_mode: str | None = None
    # Normal force (N) each finger presses the object with at the end of the squeeze, by finger name.
    finger_forces_n: dict = dataclasses.field(default_factory=dict)
    # Normal force (N) each finger presses the hand's other fingers with then (a thumb that slid off
    # the object onto a finger), by finger name.
    finger_self_forces_n: dict = dataclasses.field(default_factory=dict)
    # The object's motion during the closing stage: translation (m) and rotation (deg).
    closing_motion_m: float = 0.0
    closing_motion_deg: float = 0.0
    # How far the object moved from its start before the squeeze began (m).
    pushed_m: float = 0.0
    # How far it moved during the squeeze (m).
    squeeze_motion_m: float = 0.0
    # The largest normal force (N) the robot pressed the object with, summed over its contacts, at a
    # sample time before the closing began (the path from home and the approach: the open hand
    # arriving), and the sample's time (s; None when nothing touched it).
    approach_force_n: float = 0.0
    approach_force_t: float | None = None
    # The closing fingers that contact stopped (the others closed on nothing).
    stopped_fingers: list[str] = dataclasses.field(default_factory=list)
    # The disturbance test: the object's displacement (m) over each direction's push, in the order
    # of pipeline.judge.DISTURBANCE_DIRECTIONS; None when not run.
    disturbance_m: list[float] | None = None
    # How many of the pushes it survived (None when not run).
    disturbances_survived: int | None = None
    # The simulation's error when it failed during the pushes (the first line; None when it did not):
    # the lift's verdict stands, and the pushes from the one it failed in count as lost.
    disturbance_error: str | None = None
    # Wall-clock seconds of the simulation up to the end of the hold, where the lift is judged (the
    # disturbance test, when run, takes the rest of wall_s).
    lift_wall_s: float = 0.0
    # Simulated time (s) at which a `stop_when_lost` execution stopped, the object lost for good
    # (None: it ran to the end).
    stopped_lost_s: float | None = None


def fingers_touching(plant, plant_context, hand, object_body) -> list[str]:
    """Returns the names of the hand's fingers (description order) with a link in contact with object_body."""
    return [f for f, n in finger_normal_forces(plant, plant_context, hand, object_body, count=True).items() if n > 0]


def _point_pair_normals(plant, plant_context):
    """Yields (body A, body B, normal force (N)) of every point-pair contact in the plant's contact results."""
    results = plant.get_contact_results_output_port().Eval(plant_context)
    for i in range(results.num_point_pair_contacts()):
        info = results.point_pair_contact_info(i)
        normal = abs(float(np.dot(info.contact_force(), info.point_pair().nhat_BA_W)))
        yield plant.get_body(info.bodyA_index()), plant.get_body(info.bodyB_index()), normal


def finger_normal_forces(plant, plant_context, hand, object_body, count: bool = False) -> dict[str, float]:
    """Returns {finger name: summed normal force (N) of its links' contacts with object_body}, every
    finger of the description (0 when it does not touch); count: the number of contacts instead."""
    link_finger = {link: f.name for f in hand.fingers for link in f.links}
    out = {f.name: 0.0 for f in hand.fingers}
    for A, B, normal in _point_pair_normals(plant, plant_context):
        if object_body.index() not in (A.index(), B.index()):
            continue
        finger = link_finger.get((B if A.index() == object_body.index() else A).name())
        if finger is not None:
            out[finger] += 1.0 if count else normal
    return out


def _robot_object_normals(plant, plant_context, robot_models, object_body):
    """Yields the normal force (N) of every contact between a body of the model instances
    robot_models (the arm's, the hand's) and object_body."""
    for A, B, normal in _point_pair_normals(plant, plant_context):
        if object_body.index() in (A.index(), B.index()):
            other = B if A.index() == object_body.index() else A
            if other.model_instance() in robot_models:
                yield normal


def robot_force(plant, plant_context, robot_models, object_body) -> float:
    """The summed normal force (N) of the robot's contacts with object_body (robot_models: the
    arm's and the hand's model instances)."""
    return float(sum(_robot_object_normals(plant, plant_context, robot_models, object_body)))


def robot_touches(plant, plant_context, robot_models, object_body) -> bool:
    """Whether any body of the model instances robot_models (the arm's, the hand's) is in contact
    with object_body."""
    return any(True for _ in _robot_object_normals(plant, plant_context, robot_models, object_body))


def finger_self_forces(plant, plant_context, hand, hand_model) -> dict[str, float]:
    """Returns {finger name: summed normal force (N) of its links' contacts with the links of the
    hand's other fingers}, every finger of the description (a contact counts for both fingers);
    hand_model: the hand's model instance in the plant."""
    link_finger = {link: f.name for f in hand.fingers for link in f.links}
    out = {f.name: 0.0 for f in hand.fingers}
    for A, B, normal in _point_pair_normals(plant, plant_context):
        if A.model_instance() != hand_model or B.model_instance() != hand_model:
            continue
        fa, fb = link_finger.get(A.name()), link_finger.get(B.name())
        if fa is not None and fb is not None and fa != fb:
            out[fa] += normal
            out[fb] += normal
    return out


# An object left this close (m) to its height when the hand began to close, untouched, after the
# squeeze is on the table: lost for good (execute_plan's stop_when_lost).
LOST_HEIGHT_M = 0.005


class _Disturbance(LeafSystem):
    """A force on the object's centre of mass: from t0, `accel` * mass along each direction in turn for
    `duration` s (DexGraspBench's disturbance test); zero otherwise."""

    def __init__(self, body, t0: float, duration: float, accel: float, mass: float, p_BoBcm_B):
        super().__init__()
        self._body, self._t0, self._duration = body.index(), t0, duration
        self._force = accel * mass
        self._p = np.asarray(p_BoBcm_B, float)
        self.DeclareAbstractOutputPort(
            "forces", lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]), self._calc
        )

    def _calc(self, context, output):
        t = context.get_time() - self._t0
        f = np.zeros(3)
        k = int(t // self._duration) if t >= 0 else -1
        if 0 <= k < len(DISTURBANCE_DIRECTIONS):
            f = self._force * DISTURBANCE_DIRECTIONS[k]
        push = ExternallyAppliedSpatialForce()
        push.body_index = self._body
        push.p_BoBq_B = self._p
        push.F_Bq_W = SpatialForce(np.zeros(3), f)
        output.set_value([push])


def _arm_source(builder, plant, model, times, q_knots, joint_names):
    """Connects a TrajectorySource of [q; v] through the knots to `model`'s desired-state port."""
    order = actuated_order(plant, model)
    perm = [joint_names.index(n) for n in order]
    traj = spline(times, np.asarray(q_knots)[:, perm])
    source = builder.AddSystem(TrajectorySource(traj, output_derivative_order=1))
    builder.Connect(source.get_output_port(), plant.get_desired_state_input_port(model))
    return traj


@dataclasses.dataclass
class Execution:
    """The outcome of an execution, with a trace of the hand for recording demonstrations."""

    result: LiftResult
    # Samples from the closing's start to the squeeze's end: time (s), actuated hand joints
    # (n_actuated,), fingers touching, and the object's and the hand base's actual poses X_WO, X_WH (4, 4).
    closing_trace: list = dataclasses.field(default_factory=list)
    # Arm joints at the pre-grasp and at the grasp, from inverse kinematics.
    q_arm_pre: np.ndarray | None = None
    q_arm_grasp: np.ndarray | None = None
    # The plan that was executed.
    plan: JointPlan | None = None


def execute_plan(
    scenario,
    object_model: str,
    X_WO: np.ndarray,
    plan: JointPlan,
    meshcat=None,
    record: bool = True,
    physics: Physics | None = None,
    disturbance: bool = False,
    closing_dt: float = 0.02,
    on_sample=None,
    stop_when_lost: bool = False,
) -> Execution:
    """Simulates a joint-space plan on a free object resting at X_WO (4, 4); physics decides.

    object_model: SDF file, package:// URL or SDF text of the object. physics: the object's friction
    and mass factor (None: the scenario's friction and the nominal mass). disturbance: after the
    hold, the judge's disturbance test (scenario.evaluation). The judge's rules are
    scenario.evaluation's. on_sample: called as on_sample(t, plant, plant_context) at every sample
    time (every 0.25 s, and every closing_dt while the hand closes and squeezes), for reports.
    stop_when_lost: end the simulation once the verdict cannot change (for the verification, which
    needs the verdict and the height, not the rest of the lift): after the squeeze, when at two
    sample times in a row nothing of the robot touches the object and it stands within
    LOST_HEIGHT_M of its height when the hand began to close (on the table, left behind; the hand
    only rises from there, so nothing can lift it again). The lift is then its height at that time.
    """
    judge: EvaluationConfig = scenario.evaluation
    if physics is not None:
        sim = dataclasses.replace(scenario.simulation, object_friction=physics.object_friction)
        scenario = dataclasses.replace(scenario, simulation=sim)
    station = build_station(scenario, objects={"object": (object_model, RigidTransform(X_WO))})
    plant, builder = station.plant, station.builder
    body = plant.get_body(plant.GetBodyIndices(station.objects["object"])[0])
    hand = station.hand
    knots = distinct_knots(plan.knots)
    times = [k[0] for k in knots]
    t_end = plan.duration
    _arm_source(builder, plant, station.arm_model, times, [k[1] for k in knots], station.arm.joints)
    closer = None
    if plan.closing is not None:
        upto = [k for k in knots if k[0] <= plan.t_close + 1e-9]
        if len(upto) < 2:
            upto = [upto[0], (upto[0][0] + 1e-3, upto[0][1], upto[0][2])]
        approach = spline([k[0] for k in upto], [k[2] for k in upto])
        closer = builder.AddSystem(HandCloser(plant, station.hand_model, hand, approach, plan.closing))
        builder.Connect(plant.get_state_output_port(), closer.get_input_port())
        builder.Connect(closer.get_output_port(), plant.get_desired_state_input_port(station.hand_model))
    else:
        _arm_source(builder, plant, station.hand_model, times, [k[2] for k in knots], hand.actuated_joints)
    M = body.default_spatial_inertia()
    mass = M.get_mass() * (physics.mass_scale if physics is not None else 1.0)
    t_disturb = t_end
    if disturbance and judge.disturbance_s > 0:
        push = builder.AddSystem(
            _Disturbance(body, t_end, judge.disturbance_s, judge.disturbance_accel, mass, M.get_com())
        )
        builder.Connect(push.get_output_port(), plant.get_applied_spatial_force_input_port())
        t_disturb = t_end + judge.disturbance_s * len(DISTURBANCE_DIRECTIONS)
    visualizer = None
    if meshcat is not None:
        visualizer = add_visualizer(builder, station.scene_graph, meshcat)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    if physics is not None and physics.mass_scale != 1.0:
        body.SetSpatialInertiaInBodyFrame(plant_context, SpatialInertia(mass, M.get_com(), M.get_unit_inertia()))
    plant.SetPositions(plant_context, station.arm_model, knots[0][1])
    plant.SetPositions(plant_context, station.hand_model, _hand_positions(plant, station, knots[0][2]))
    X_WO0 = plant.EvalBodyPoseInWorld(plant_context, body).GetAsMatrix4()
    z0 = X_WO0[2, 3]
    hand_joints = [plant.GetJointByName(n, station.hand_model) for n in hand.actuated_joints]
    palm = plant.GetBodyByName(hand.base_link, station.hand_model)
    if visualizer is not None and record:
        # The page opens on the object and the hand, not on Meshcat's far default view; its world
        # axes would cross the scene.
        meshcat.SetProperty("/Axes", "visible", False)
        meshcat.SetCameraPose(X_WO0[:3, 3] + np.array([0.45, -0.45, 0.35]), X_WO0[:3, 3] + np.array([0.0, 0.0, 0.05]))
        visualizer.StartRecording()
    simulator.Initialize()
    closing = plan.closing
    t_close = plan.t_close
    t_squeeze = closing.t_squeeze if closing is not None else plan.t_close
    t_closed = plan.t_closed
    trace, closing_trace = [], []
    poses = {}
    t0 = time.perf_counter()
    marks = [t_close, t_squeeze, t_closed, plan.t_lifted, t_end]
    if t_disturb > t_end:
        marks += list(t_end + judge.disturbance_s * np.arange(1, len(DISTURBANCE_DIRECTIONS) + 1))
    sample_times = np.unique(
        np.r_[np.arange(0.25, t_disturb + 1e-9, 0.25), np.arange(t_close, t_closed + 1e-9, closing_dt), marks].round(6)
    )
    lifted_z = lift = forces = self_forces = lift_wall = None
    disturbance_error = None
    fingers, stopped = [], []
    off_table = False

    def near(a, b):
        return abs(a - b) < 1e-6

    X_now = X_WO0
    robot_models = {station.arm_model, station.hand_model}
    untouched = 0
    stopped_lost = None
    approach_force, approach_force_t = 0.0, None

    for t in sample_times:
        if t > t_end + 1e-6 and np.linalg.norm(X_now[:3, 3] - poses["end"][:3, 3]) > 2 * judge.disturbance_max_m:
            # The pushes have already lost the object (it may be falling off the table): the rest fail.
            break
        try:
            simulator.AdvanceTo(float(t))
        except RuntimeError as e:
            if t <= t_end + 1e-6:
                raise
            # The lift and the hold are judged; the solver failed in a push after them (SAP does, on
            # rare contact configurations). The pushes not simulated count as not survived.
            disturbance_error = str(e).splitlines()[0]
            break
        if on_sample is not None:
            on_sample(float(t), plant, plant_context)
        X_now = plant.EvalBodyPoseInWorld(plant_context, body).GetAsMatrix4()
        z = float(X_now[2, 3] - z0)
        if lift is None and X_now[2, 3] < -judge.off_table_m:
            # Off the table before the hold ended: nothing can lift it now, and with no floor it
            # would fall on; the trial ends here, its lift where the object is.
            off_table, lift = True, z
            break
        for name, mark in (("close", t_close), ("squeeze", t_squeeze), ("closed", t_closed), ("end", t_end)):
            if t >= mark - 1e-6 and name not in poses:
                poses[name] = X_now
                if name == "end":
                    lift_wall = time.perf_counter() - t0
        if t < t_close - 1e-9:
            # Observed only, at the sample times there are anyway: the simulation is the same.
            f = robot_force(plant, plant_context, robot_models, body)
            if f > approach_force:
                approach_force, approach_force_t = f, float(t)
        if t_close - 1e-9 <= t <= t_closed + 1e-9:
            q_now = np.array([j.get_angle(plant_context) for j in hand_joints])
            X_WH_now = plant.EvalBodyPoseInWorld(plant_context, palm).GetAsMatrix4()
            touching = fingers_touching(plant, plant_context, hand, body)
            closing_trace.append((float(t), q_now, touching, X_now, X_WH_now))
        if t >= t_squeeze - 1e-6 and closer is not None and not stopped:
            stopped = closer.stopped_fingers(closer.GetMyContextFromRoot(context)) or [""]
        if t >= t_closed - 1e-6 and forces is None:
            forces = finger_normal_forces(plant, plant_context, hand, body)
            self_forces = finger_self_forces(plant, plant_context, hand, station.hand_model)
        if t >= plan.t_lifted - 1e-6 and lifted_z is None:
            lifted_z = z
        if t >= t_end - 1e-6 and lift is None:
            lift = z
            fingers = fingers_touching(plant, plant_context, hand, body)
        if stop_when_lost and lift is None and forces is not None and t > t_closed + 1e-6:
            # Against its height when the hand began to close: a perceived model offset by the
            # localisation error may have settled a few mm onto the table before.
            settled = float(X_now[2, 3] - poses["close"][2, 3])
            left = abs(settled) < LOST_HEIGHT_M and not robot_touches(plant, plant_context, robot_models, body)
            untouched = untouched + 1 if left else 0
            if untouched >= 2:
                stopped_lost = float(t)
                lift = z
                lifted_z = z if lifted_z is None else lifted_z
                fingers = []  # nothing of the robot touches it
                break
        if t > t_end + 1e-6 and near((t - t_end) / judge.disturbance_s, round((t - t_end) / judge.disturbance_s)):
            poses[f"push{int(round((t - t_end) / judge.disturbance_s))}"] = X_now
        if abs(t / 0.25 - round(t / 0.25)) < 1e-6 or near(t, t_end):
            trace.append((float(t), z))
    wall = time.perf_counter() - t0
    if lift_wall is None:
        lift_wall = wall
    stopped = [f for f in stopped if f]
    forces = forces or {f.name: 0.0 for f in hand.fingers}
    self_forces = self_forces or {f.name: 0.0 for f in hand.fingers}
    html = None
    if visualizer is not None:
        if record:
            visualizer.StopRecording()
            visualizer.PublishRecording()
        else:
            diagram.ForcedPublish(context)
        html = meshcat.StaticHtml()
    gripping = sum(1 for f in forces.values() if f >= judge.grip_force_n)
    pushed = pose_change(X_WO0, poses.get("squeeze", X_WO0))[0]
    moved_m, moved_deg = pose_change(poses.get("close", X_WO0), poses.get("squeeze", X_WO0))
    squeezed = pose_change(poses.get("squeeze", X_WO0), poses.get("closed", X_WO0))[0]
    mode = failure_mode(judge, lift, lifted_z, len(fingers), gripping, pushed, off_table, squeezed)
    disturbance_m = survived = None
    if t_disturb > t_end and "end" in poses:
        # A push the simulation did not get to (the object was lost before it) counts as lost.
        last = poses.get(f"push{len(DISTURBANCE_DIRECTIONS)}")
        marks = [poses["end"]] + [poses.get(f"push{k}", X_now) for k in range(1, len(DISTURBANCE_DIRECTIONS) + 1)]
        disturbance_m = [float(np.linalg.norm(b[:3, 3] - a[:3, 3])) for a, b in zip(marks[:-1], marks[1:], strict=True)]
        if last is None:
            lost = next(k for k in range(1, len(DISTURBANCE_DIRECTIONS) + 1) if f"push{k}" not in poses)
            disturbance_m[lost - 1 :] = [float("inf")] * (len(DISTURBANCE_DIRECTIONS) - lost + 1)
        survived = int(sum(d < judge.disturbance_max_m for d in disturbance_m)) if mode is None else 0
    result = LiftResult(
        lift_m=lift,
        fingers_in_contact=fingers,
        success=mode is None,
        wall_s=wall,
        lift_wall_s=lift_wall,
        sim_s=t_disturb,
        height_trace=trace,
        html=html,
        failure_mode=mode,
        finger_forces_n={k: round(v, 3) for k, v in forces.items()},
        finger_self_forces_n={k: round(v, 3) for k, v in self_forces.items()},
        closing_motion_m=moved_m,
        closing_motion_deg=moved_deg,
        pushed_m=pushed,
        squeeze_motion_m=squeezed,
        approach_force_n=approach_force,
        approach_force_t=approach_force_t,
        stopped_fingers=stopped,
        disturbance_m=disturbance_m,
        disturbances_survived=survived,
        disturbance_error=disturbance_error,
        stopped_lost_s=stopped_lost,
    )
    return Execution(result=result, closing_trace=closing_trace, plan=plan)


def _hand_positions(plant, station, q_act: np.ndarray) -> np.ndarray:
    """Returns the hand model's position vector for actuated values q_act, coupled joints following."""
    hand = station.hand
    context = plant.CreateDefaultContext()
    for name, value in hand.joint_values(q_act).items():
        plant.GetJointByName(name, station.hand_model).set_angle(context, value)
    return plant.GetPositions(context, station.hand_model)
