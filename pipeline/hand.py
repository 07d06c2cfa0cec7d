"""Hand and arm descriptions: typed YAML files that say everything the pipeline knows of a robot.

A hand description (models/hands/<id>.yaml) names the model by package:// URL, the links that get
contact models, the actuated and the coupled joints, limits, the mount on the arm, an open
pre-shape and the drive gains. All later code reads hands only through it, so a new hand is a new
file. Arm descriptions (models/arms/<id>.yaml) do the same for arms.
"""

import dataclasses
from pathlib import Path

import numpy as np
from pydrake.common.yaml import yaml_load_typed

from pipeline.errors import UserError
from pipeline.paths import models_dir, resolve_url
from pipeline.poses import Pose


@dataclasses.dataclass
class Finger:
    # Name of the finger.
    name: str = ""
    # Links (from HandDescription.links) that belong to this finger.
    links: list[str] = dataclasses.field(default_factory=list)
    # Name of a frame at the fingertip reference point.
    tip_frame: str = ""


@dataclasses.dataclass
class CoupledJoint:
    # The joint that follows another: q[joint] = multiplier * q[follows] + offset.
    joint: str = ""
    # The actuated joint it follows.
    follows: str = ""
    # Gear ratio of the coupling.
    multiplier: float = 1.0
    # Offset of the coupling, radians.
    offset: float = 0.0


@dataclasses.dataclass
class Mount(Pose):
    """The hand-base frame relative to a frame of the arm (xyz in m, rpy_deg in degrees)."""

    # Frame of the arm model that the hand base is welded to.
    parent_frame: str = ""


@dataclasses.dataclass
class Gains:
    # Proportional gain of the in-plant PD drive, N m / rad.
    kp: float = 1.0
    # Derivative gain of the in-plant PD drive, N m s / rad.
    kd: float = 0.1


@dataclasses.dataclass
class FingerClosing:
    """How one finger closes: along a direction in joint space until contact stops it, then it grips."""

    # Flexion direction in joint space, {actuated joint of this finger: weight}; normalised to unit
    # length. Joints not named (the abduction) hold their value while the finger closes.
    flexion: dict[str, float] = dataclasses.field(default_factory=dict)
    # Drive torque (N m, the norm over the flexion joints) along the flexion direction with which the
    # finger squeezes after contact has stopped it.
    grip_torque: float = 1.0


@dataclasses.dataclass
class Closing:
    """The hand's closing controller (as the DLR hands' impedance control): each finger closes along
    its flexion direction at `speed` until its drive senses `touch_torque` along the way (contact),
    stops there, and then squeezes with its grip torque, as a stage of its own."""

    # Closing speed along a finger's path in joint space, rad/s.
    speed: float = 1.0
    # Drive torque along the closing path (N m) at which the controller senses contact.
    touch_torque: float = 0.05
    # Travel past the planned contact configuration, rad, before a finger that met nothing stops.
    max_travel: float = 1.5
    # Per finger (by name), its flexion direction and grip torque; a finger not listed never closes.
    fingers: dict[str, FingerClosing] = dataclasses.field(default_factory=dict)


@dataclasses.dataclass
class HandDescription:
    # Short id used on the command line (e.g. dlr_hit_2).
    id: str = ""
    # Human-readable name.
    name: str = ""
    # The hand model (SDF or URDF), as a package:// URL.
    model_url: str = ""
    # The body whose frame is the hand-base (wrist) frame H.
    base_link: str = ""
    # The hand parts H_i that get contact models, in a fixed order.
    links: list[str] = dataclasses.field(default_factory=list)
    # Fingers, for counting how many touch an object.
    fingers: list[Finger] = dataclasses.field(default_factory=list)
    # Actuated joints, in the order of the columns of a joint vector (n, n_actuated).
    actuated_joints: list[str] = dataclasses.field(default_factory=list)
    # Joints driven by another joint.
    coupled_joints: list[CoupledJoint] = dataclasses.field(default_factory=list)
    # Optional [lower, upper] limits (radians) of actuated joints that narrow the model's limits.
    joint_limits: dict[str, list[float]] = dataclasses.field(default_factory=dict)
    # The arm (models/arms/<id>.yaml) the hand is mounted on unless a scenario names another; the
    # mount's parent_frame is a frame of that arm.
    arm: str = ""
    # Where the hand sits on the arm.
    mount: Mount = dataclasses.field(default_factory=Mount)
    # Open pre-shape, radians; unlisted actuated joints are 0.
    open_preshape: dict[str, float] = dataclasses.field(default_factory=dict)
    # Gains of the joint drives.
    gains: Gains = dataclasses.field(default_factory=Gains)
    # How the fingers close and grip.
    closing: Closing = dataclasses.field(default_factory=Closing)

    @property
    def n_actuated(self) -> int:
        return len(self.actuated_joints)

    def preshape_vector(self) -> np.ndarray:
        """Returns the open pre-shape as a vector (n_actuated,)."""
        q = np.zeros(self.n_actuated)
        for name, value in self.open_preshape.items():
            q[self.actuated_joints.index(name)] = value
        return q

    def joint_values(self, q_act) -> dict[str, float]:
        """Returns {joint name: value} of every driven joint for actuated values q_act (n_actuated,)."""
        values = dict(zip(self.actuated_joints, (float(v) for v in q_act), strict=True))
        for c in self.coupled_joints:
            values[c.joint] = c.multiplier * values[c.follows] + c.offset
        return values

    def validate(self) -> None:
        """Checks the description for internal consistency (not against the model); raises UserError."""
        for field in ("id", "model_url", "base_link"):
            if not getattr(self, field):
                raise UserError(f"hand description: '{field}' is empty")
        if not self.links or not self.actuated_joints:
            raise UserError(f"hand {self.id}: 'links' and 'actuated_joints' must not be empty")
        for kind, names in (("link", self.links), ("actuated joint", self.actuated_joints)):
            dup = {n for n in names if names.count(n) > 1}
            if dup:
                raise UserError(f"hand {self.id}: repeated {kind} names: {', '.join(sorted(dup))}")
        act = set(self.actuated_joints)
        for c in self.coupled_joints:
            if c.follows not in act:
                raise UserError(f"hand {self.id}: coupled joint {c.joint} follows {c.follows}, which is not actuated")
            if c.joint in act:
                raise UserError(f"hand {self.id}: joint {c.joint} is both actuated and coupled")
        for name in [*self.open_preshape, *self.joint_limits]:
            if name not in act:
                raise UserError(f"hand {self.id}: unknown actuated joint '{name}'")
        for f in self.fingers:
            bad = [n for n in f.links if n not in self.links]
            if bad:
                raise UserError(f"hand {self.id}: finger {f.name} names unknown links: {', '.join(bad)}")
        names = [f.name for f in self.fingers]
        for finger, fc in self.closing.fingers.items():
            if finger not in names:
                raise UserError(f"hand {self.id}: closing names unknown finger '{finger}'")
            bad = [n for n in fc.flexion if n not in act]
            if bad:
                raise UserError(f"hand {self.id}: closing of {finger} names unknown actuated joints: {', '.join(bad)}")
            if not fc.flexion or np.linalg.norm(list(fc.flexion.values())) == 0:
                raise UserError(f"hand {self.id}: closing of {finger} has no flexion direction")
            if fc.grip_torque < 0:
                raise UserError(f"hand {self.id}: closing of {finger}: grip_torque must not be negative")

    def finger_joints(self, finger: str) -> list[int]:
        """Returns the indices (into actuated_joints) of a finger's joints: those its flexion names."""
        fc = self.closing.fingers.get(finger)
        return [] if fc is None else [self.actuated_joints.index(n) for n in fc.flexion]

    def flexion_vector(self, finger: str) -> np.ndarray:
        """Returns a finger's unit flexion direction as a vector (n_actuated,), zero elsewhere."""
        d = np.zeros(self.n_actuated)
        for name, w in self.closing.fingers[finger].flexion.items():
            d[self.actuated_joints.index(name)] = w
        return d / np.linalg.norm(d)


@dataclasses.dataclass
class ArmDescription:
    # Short id (e.g. kuka_lwr4).
    id: str = ""
    # Human-readable name.
    name: str = ""
    # The arm model, as a package:// URL.
    model_url: str = ""
    # The arm's base body, welded to the world at base_pose.
    base_link: str = ""
    # X_WB: the base body's pose in the world (the table's top face is z = 0).
    base_pose: Pose = dataclasses.field(default_factory=Pose)
    # The arm's joints, in order from the base.
    joints: list[str] = dataclasses.field(default_factory=list)
    # Home configuration, radians.
    home: list[float] = dataclasses.field(default_factory=list)
    # Gains of the joint drives.
    gains: Gains = dataclasses.field(default_factory=Gains)


def _load(schema, kind: str, id_or_path: str):
    folder = models_dir() / kind
    path = Path(id_or_path)
    if id_or_path.startswith("package://"):
        path = resolve_url(id_or_path)
    elif not (path.suffix in (".yaml", ".yml") and path.exists()):
        path = folder / f"{id_or_path}.yaml"
        if not path.is_file():
            known = ", ".join(available(kind)) or "none"
            raise UserError(f"unknown {kind[:-1]} '{id_or_path}' (known: {known})")
    try:
        desc = yaml_load_typed(schema=schema, filename=str(path))
    except Exception as e:
        raise UserError(f"malformed {kind[:-1]} description {path}: {e}") from None
    return desc, path


def available(kind: str = "hands") -> list[str]:
    """Returns the ids of the descriptions in models/<kind>/ (kind: 'hands' or 'arms')."""
    folder = models_dir() / kind
    return sorted(p.stem for p in folder.glob("*.yaml") if not p.name.endswith(".kinematics.yaml"))


def load_hand(id_or_path: str = "dlr_hit_2") -> HandDescription:
    """Returns the hand description for an id (models/hands/<id>.yaml), a path or a package:// URL."""
    desc, path = _load(HandDescription, "hands", id_or_path)
    desc.validate()
    resolve_url(desc.model_url)  # A missing model file is an error now, not at the first plant.
    return desc


def load_arm(id_or_path: str = "kuka_lwr4") -> ArmDescription:
    """Returns the arm description for an id (models/arms/<id>.yaml), a path or a package:// URL."""
    desc, path = _load(ArmDescription, "arms", id_or_path)
    if not desc.joints or len(desc.home) != len(desc.joints):
        raise UserError(f"arm {desc.id}: 'home' must give one value per joint")
    resolve_url(desc.model_url)
    return desc


def check_against_plant(hand: HandDescription, plant, model) -> None:
    """Checks that every link and joint the description names exists in the model; raises UserError."""
    bodies = {plant.get_body(b).name() for b in plant.GetBodyIndices(model)}
    joints = {plant.get_joint(j).name() for j in plant.GetJointIndices(model)}
    frames = {plant.get_frame(f).name() for f in plant.GetFrameIndices(model)}
    missing_links = [n for n in [hand.base_link, *hand.links] if n not in bodies]
    named_joints = [*hand.actuated_joints, *(c.joint for c in hand.coupled_joints)]
    missing_joints = [n for n in named_joints if n not in joints]
    missing_frames = [f.tip_frame for f in hand.fingers if f.tip_frame and f.tip_frame not in frames]
    problems = []
    if missing_links:
        problems.append("unknown links: " + ", ".join(missing_links))
    if missing_joints:
        problems.append("unknown joints: " + ", ".join(missing_joints))
    if missing_frames:
        problems.append("unknown frames: " + ", ".join(missing_frames))
    if problems:
        raise UserError(f"hand {hand.id} does not match its model {hand.model_url}: " + "; ".join(problems))
