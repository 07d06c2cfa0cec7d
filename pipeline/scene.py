"""The work cell in one MultibodyPlant: table, arm, the hand on its flange, and the objects of a run.

Composed by Drake model directives: the scene's *.dmd.yaml file (the table), the arm at its
description's base pose, the hand at its description's mount, then each object, all by package://
URL through pipeline.paths.
"""

import dataclasses
import functools

import numpy as np
from pydrake.common.schema import Rotation, Transform
from pydrake.geometry import RoleAssign
from pydrake.math import RollPitchYaw
from pydrake.multibody.parsing import (
    AddModel,
    AddWeld,
    LoadModelDirectives,
    ModelDirective,
    ModelDirectives,
    ProcessModelDirectives,
)
from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction, MultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import JointActuatorIndex, PdControllerGains
from pydrake.systems.framework import DiagramBuilder

from pipeline.errors import UserError
from pipeline.hand import ArmDescription, HandDescription, check_against_plant, load_arm, load_hand
from pipeline.paths import make_parser, resolve_url
from pipeline.poses import Pose


def _plant_config() -> MultibodyPlantConfig:
    # Point contact with SAP: the combination that simulates a hand closing on and lifting an
    # object faster than real time here (hydroelastic is several times slower), and the one that
    # honours the hand's coupler constraints.
    return MultibodyPlantConfig(
        time_step=0.002,
        contact_model="point",
        discrete_contact_approximation="sap",
        penetration_allowance=0.001,
    )


@dataclasses.dataclass
class SimulationConfig:
    # Drake's plant settings: time step, contact model, discrete contact approximation.
    plant: MultibodyPlantConfig = dataclasses.field(default_factory=_plant_config)
    # Coulomb friction (static = dynamic) of the hand's collision geometry.
    hand_friction: float = 1.0
    # Coulomb friction of the object where nothing draws its own (recording a demonstration, the
    # scripted grasp); the trials' judge draws it per trial (evaluation.object_friction).
    object_friction: float = 0.8
    # Coulomb friction of the table top.
    table_friction: float = 0.5
    # The robot's drives cancel gravity on its own links, as the LWR's and the DLR hands'
    # controllers do; the object always feels gravity.
    robot_gravity_compensation: bool = True


@dataclasses.dataclass
class Station:
    """The plant of a run and the model instances in it."""

    builder: DiagramBuilder
    plant: object
    scene_graph: object
    hand: HandDescription
    arm: ArmDescription
    hand_model: object
    arm_model: object
    table_model: object
    objects: dict  # object name -> ModelInstanceIndex


def _transform(pose: Pose) -> Transform:
    return Transform(translation=pose.xyz, rotation=Rotation(RollPitchYaw(np.radians(pose.rpy_deg))))


def _robot_directives(hand: HandDescription, arm: ArmDescription) -> list:
    """The arm welded to the world at its base pose and the hand welded to the arm at its mount."""
    m = hand.mount
    return [
        ModelDirective(add_model=AddModel(file=arm.model_url, name=arm.id)),
        ModelDirective(
            add_weld=AddWeld(parent="world", child=f"{arm.id}::{arm.base_link}", X_PC=_transform(arm.base_pose))
        ),
        ModelDirective(add_model=AddModel(file=hand.model_url, name=hand.id)),
        ModelDirective(
            add_weld=AddWeld(
                parent=f"{arm.id}::{m.parent_frame}", child=f"{hand.id}::{hand.base_link}", X_PC=_transform(m)
            )
        ),
    ]


def scenario_arm_id(scenario, hand: HandDescription) -> str:
    """The id of the scenario's arm, or (when the scenario names none) of the one the hand description
    names; "" when neither names one."""
    return scenario.arm or hand.arm


def scenario_arm(scenario, hand: HandDescription) -> ArmDescription:
    """The scenario's arm, or (when the scenario names none) the one the hand description names."""
    arm_id = scenario_arm_id(scenario, hand)
    if not arm_id:
        raise UserError(f"hand {hand.id} names no arm and the scenario names none (set `arm:` in either)")
    return load_arm(arm_id)


def set_friction(plant, scene_graph, model, mu: float) -> None:
    """Sets the Coulomb friction (static = dynamic = mu) of every collision geometry of `model`."""
    inspector = scene_graph.model_inspector()
    source_id = plant.get_source_id()
    for body_index in plant.GetBodyIndices(model):
        for gid in plant.GetCollisionGeometriesForBody(plant.get_body(body_index)):
            props = inspector.GetProximityProperties(gid)
            props.UpdateProperty("material", "coulomb_friction", CoulombFriction(mu, mu))
            scene_graph.AssignRole(source_id, gid, props, RoleAssign.kReplace)


def build_station(
    scenario,
    builder: DiagramBuilder | None = None,
    objects: dict | None = None,
    plant_config: MultibodyPlantConfig | None = None,
    finalize: bool = True,
) -> Station:
    """Returns the Station of a scenario: table and arm from its directives, the hand, and `objects`.

    objects: {name: (model URL or SDF text, X_WO RigidTransform of its free body, or None to weld
    nothing and leave the model's own pose)}. Model URLs are package:// URLs or file paths.
    """
    builder = builder or DiagramBuilder()
    config = plant_config or scenario.simulation.plant
    plant, scene_graph = AddMultibodyPlant(config, builder)
    parser = make_parser(plant)
    hand = load_hand(scenario.hand)
    arm = scenario_arm(scenario, hand)
    try:
        directives = LoadModelDirectives(str(resolve_url(scenario.directives)))
        added = ProcessModelDirectives(directives, plant, parser)
        added += ProcessModelDirectives(ModelDirectives(directives=_robot_directives(hand, arm)), plant, parser)
    except UserError:
        raise
    except Exception as e:
        raise UserError(f"cannot build the scene: {str(e).splitlines()[0]}") from None
    names = {a.model_name: a.model_instance for a in added}
    hand_model = names[hand.id]
    check_against_plant(hand, plant, hand_model)
    object_models = {}
    for name, (model, X_WO) in (objects or {}).items():
        if model.lstrip().startswith("<"):
            (instance,) = parser.AddModelsFromString(model, "sdf")
        else:
            (instance,) = parser.AddModels(url=model) if "://" in model else parser.AddModels(model)
        if plant.GetModelInstanceName(instance) != name:
            plant.RenameModelInstance(instance, name)
        if X_WO is not None:
            # An object is one rigid body; its first body carries the free joint.
            plant.SetDefaultFloatingBaseBodyPose(plant.get_body(plant.GetBodyIndices(instance)[0]), X_WO)
        object_models[name] = instance
    sim = scenario.simulation
    set_friction(plant, scene_graph, hand_model, sim.hand_friction)
    set_friction(plant, scene_graph, names.get("table", hand_model), sim.table_friction)
    for instance in object_models.values():
        set_friction(plant, scene_graph, instance, sim.object_friction)
    if sim.robot_gravity_compensation:
        plant.set_gravity_enabled(hand_model, False)
        plant.set_gravity_enabled(names[arm.id], False)
    gains = {hand_model: hand.gains, names[arm.id]: arm.gains}
    # (GetJointActuatorIndices(model) is empty before Finalize, so walk all actuators.)
    for i in range(plant.num_actuators()):
        actuator = plant.get_mutable_joint_actuator(JointActuatorIndex(i))
        g = gains.get(actuator.model_instance())
        if g is not None:
            actuator.set_controller_gains(PdControllerGains(p=g.kp, d=g.kd))
    if finalize:
        plant.Finalize()
    return Station(
        builder=builder,
        plant=plant,
        scene_graph=scene_graph,
        hand=hand,
        arm=arm,
        hand_model=hand_model,
        arm_model=names[arm.id],
        table_model=names.get("table"),
        objects=object_models,
    )


@dataclasses.dataclass(frozen=True)
class ArmReach:
    """Where an arm with a spherical wrist can put its hand, as a condition on the wrist pose alone.

    The wrist centre C (where the last joints' axes meet, p_HC in the hand frame, fixed by the mount)
    must lie between r_min and r_max (m) of the shoulder S (the point the first two joints turn
    about, p_WS in world): the distances the arm's joint limits allow (the elbow's limit sets r_min,
    the stretched arm r_max). Necessary, not sufficient: measured on 900 annealed candidates of
    experiment 1 on the KUKA LWR 4, every one the arm's inverse kinematics reached was inside the shell
    and 94% of those inside it were reached, against 57% of all.
    """

    p_WS: np.ndarray  # (3,)
    p_HC: np.ndarray  # (3,)
    r_min: float
    r_max: float

    def outside(self, X_WH: np.ndarray, margin: float = 0.0) -> np.ndarray:
        """(n,) how far (m) each wrist pose X_WH (n, 4, 4) puts the wrist centre outside the shell
        narrowed by `margin` at both sides; 0 inside."""
        X_WH = np.asarray(X_WH, float)
        p_WC = X_WH[:, :3, 3] + X_WH[:, :3, :3] @ self.p_HC
        d = np.linalg.norm(p_WC - self.p_WS, axis=1)
        return np.maximum(d - (self.r_max - margin), 0.0) + np.maximum(self.r_min + margin - d, 0.0)


@functools.lru_cache(maxsize=8)
def arm_reach(hand: str, arm: str, samples: int = 4000) -> ArmReach | None:
    """The ArmReach of a hand on an arm (ids or description paths), read from their plant: the
    shoulder is the origin of the second joint's frame, the wrist centre the origin of the
    second-to-last one's. Both are checked to stay fixed (in world, and in the hand frame) over
    `samples` random configurations within the joint limits, whose distances give r_min and r_max.
    None for an arm whose wrist is not spherical (the points move): the planner then knows nothing
    of the arm's reach."""
    hand, arm = load_hand(hand), load_arm(arm)
    plant = MultibodyPlant(0.0)
    try:
        ProcessModelDirectives(ModelDirectives(directives=_robot_directives(hand, arm)), plant, make_parser(plant))
    except Exception as e:
        raise UserError(f"cannot build the arm {arm.id} with the hand {hand.id}: {str(e).splitlines()[0]}") from None
    plant.Finalize()
    arm_model = plant.GetModelInstanceByName(arm.id)
    joints = [plant.GetJointByName(n, arm_model) for n in arm.joints]
    if len(joints) < 4:
        return None
    H = plant.GetBodyByName(hand.base_link, plant.GetModelInstanceByName(hand.id)).body_frame()
    lower = np.array([j.position_lower_limits()[0] for j in joints])
    upper = np.array([j.position_upper_limits()[0] for j in joints])
    index = [j.position_start() for j in joints]
    context = plant.CreateDefaultContext()
    rng = np.random.default_rng(0)
    p_WS, p_HC, p_WC = np.zeros((samples, 3)), np.zeros((samples, 3)), np.zeros((samples, 3))
    # The zero configuration (a stretched arm) and the joint limits (the elbow's sets r_min) first.
    corners = [np.clip(np.zeros(len(joints)), lower, upper), lower, upper]
    for k in range(samples):
        q = plant.GetPositions(context)
        q[index] = corners[k] if k < len(corners) else rng.uniform(lower, upper)
        plant.SetPositions(context, q)
        p_WS[k] = joints[1].frame_on_child().CalcPoseInWorld(context).translation()
        p_WC[k] = joints[-2].frame_on_child().CalcPoseInWorld(context).translation()
        p_HC[k] = H.CalcPoseInWorld(context).inverse() @ p_WC[k]
    if np.ptp(p_WS, axis=0).max() > 1e-6 or np.ptp(p_HC, axis=0).max() > 1e-6:
        return None
    d = np.linalg.norm(p_WC - p_WS[0], axis=1)
    return ArmReach(p_WS[0].copy(), p_HC[0].copy(), float(d.min()), float(d.max()))


def actuated_order(plant, model) -> list[str]:
    """Returns the joint names of the actuators of `model`, in the order of its desired-state port."""
    return [plant.get_joint_actuator(a).joint().name() for a in plant.GetJointActuatorIndices(model)]
