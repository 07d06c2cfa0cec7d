"""Demonstrations: one grasp of one object, as a typed YAML file, and how to record one in Drake.

A demonstration names its hand, its object (bundled id, package:// URL or mesh file) and the
object's pose, its grasp type, and the approach: at least h_t (wrist pose and joints before
contact) and h_g (at contact). It also keeps what it was recorded from (`recording`): the wrist
pose at the grasp, the pre-grasp offset, the pre-shape and the closing target, so that
`grasp-transfer record` can record it again.

Demonstrations live per hand in models/demonstrations/<hand>/<type>-<object>.yaml;
models/demonstrations/<hand>/defaults.yaml names each grasp type's default.
"""

import dataclasses
from pathlib import Path

import numpy as np
import yaml
from pydrake.common.yaml import yaml_load_typed

from pipeline.errors import UserError
from pipeline.files import write_text_atomically
from pipeline.hand import load_hand
from pipeline.judge import pose_change
from pipeline.objects import load_object
from pipeline.paths import models_dir
from pipeline.placement import place_on_table
from pipeline.poses import Pose, pose_dict, pose_matrix
from pipeline.scripted import execute_grasp
from pipeline.trajectory import GraspMotion, UnreachableError
from pipeline.workcell import Workcell

GRASP_TYPES = ("rim", "pinch", "pinch_support", "power", "handle", "top")


@dataclasses.dataclass
class ApproachPoint:
    # "h_t" (before contact) or "h_g" (at contact); other labels are extra waypoints.
    label: str = ""
    # Wrist (hand-base frame H) pose in world.
    X_WH: Pose = dataclasses.field(default_factory=Pose)
    # Actuated joint values, radians, by joint name.
    joints: dict[str, float] = dataclasses.field(default_factory=dict)
    # The object's pose at this point, relative to the wrist pose X_WH as it really was in the
    # recording (the closing fingers may move it, the arm yields a little); None: where `object`
    # puts it.
    X_WO: Pose | None = None


@dataclasses.dataclass
class DemoObject:
    # Bundled id, package:// URL or mesh file.
    id: str = ""
    # Which of the object's checked resting poses it stands in (0: the most probable).
    rest_pose: int = 0
    # Where it stands on the table: x, y (m) and a turn about the vertical (degrees).
    xy: list[float] = dataclasses.field(default_factory=lambda: [0.1, 0.0])
    yaw_deg: float = 0.0


@dataclasses.dataclass
class Recording:
    # Wrist pose at the grasp in the object's place frame P: origin on the table under the centre
    # of the object's footprint, axes the world's turned by the object's yaw.
    X_PH: Pose = dataclasses.field(default_factory=Pose)
    # The pre-grasp: the wrist moved back by this distance against the approach direction, metres.
    approach_distance: float = 0.08
    # Approach direction in H (unit vector the wrist moves along towards the grasp).
    approach_direction_H: list[float] = dataclasses.field(default_factory=lambda: [1.0, 0.0, 0.0])
    # Joint values (rad) by name the hand opens to (unlisted: the hand's open pre-shape).
    preshape: dict[str, float] = dataclasses.field(default_factory=dict)
    # The fingers that close on the object, by name (empty: every finger of the hand's closing
    # section); the others keep their pre-shape.
    grip_fingers: list[str] = dataclasses.field(default_factory=list)
    # Closing speed (rad/s) of the recording: gentle, so that the fingers stop at contact without
    # moving the object (a recording whose object moves is refused).
    closing_speed: float = 0.3


@dataclasses.dataclass
class Demonstration:
    # <type>-<object id>, e.g. rim-water_glass.
    name: str = ""
    # Hand description id.
    hand: str = "dlr_hit_2"
    # One of GRASP_TYPES.
    grasp_type: str = ""
    # The object and its pose.
    object: DemoObject = dataclasses.field(default_factory=DemoObject)
    # The approach, in order: h_t first, h_g last.
    approach: list[ApproachPoint] = dataclasses.field(default_factory=list)
    # What the approach was recorded from.
    recording: Recording = dataclasses.field(default_factory=Recording)
    # The fingers that closed on the object and touch it at h_g: they close until contact and
    # squeeze when a transfer executes this grasp type (empty: every finger of the hand's closing).
    grip_fingers: list[str] = dataclasses.field(default_factory=list)
    # How far the object moved (m, deg) from rest until h_g, as recorded.
    object_motion: list[float] = dataclasses.field(default_factory=list)
    # Where it came from (a person, a recording run, a file).
    source: str = ""

    def point(self, label: str) -> ApproachPoint:
        for p in self.approach:
            if p.label == label:
                return p
        raise UserError(
            f"demonstration {self.name}: no approach point '{label}' (has: {[p.label for p in self.approach]})"
        )

    def joints(self, label: str, hand) -> np.ndarray:
        """Returns the actuated joints (n_actuated,) at an approach point, in the hand's order."""
        values = self.point(label).joints
        unknown = [n for n in values if n not in hand.actuated_joints]
        if unknown:
            raise UserError(f"demonstration {self.name}: unknown joints of hand {hand.id}: {', '.join(unknown)}")
        missing = [n for n in hand.actuated_joints if n not in values]
        if missing:
            raise UserError(f"demonstration {self.name}: approach point {label} lacks joints {', '.join(missing)}")
        return np.array([values[n] for n in hand.actuated_joints])

    def closing_travel(self, hand) -> dict[str, float]:
        """Returns {grip finger: radians}: how far each grip finger closed from the pre-shape h_t to
        contact h_g (the largest change of its flexion joints). The hand configuration model spans
        that closing (and as far past each end), so a finger that closed only a few of its bandwidths
        (HandModelConfig.sigma_h) can hardly open or close in a transfer."""
        dq = self.joints("h_g", hand) - self.joints("h_t", hand)
        return {f: float(np.max(np.abs(dq[hand.finger_joints(f)]), initial=0.0)) for f in self.grip_fingers}


def demo_dir(hand_id: str) -> Path:
    return models_dir() / "demonstrations" / hand_id


def available_demos(hand_id: str = "dlr_hit_2") -> list[str]:
    folder = demo_dir(hand_id)
    return sorted(p.stem for p in folder.glob("*.yaml") if p.name != "defaults.yaml")


def demo_path(name_or_path: str, hand_id: str = "dlr_hit_2") -> Path:
    """Resolves --demo: a file path, a <type>-<object> name, or a grasp type alone (its default)."""
    path = Path(name_or_path)
    if path.suffix in (".yaml", ".yml"):
        if not path.is_file():
            raise UserError(f"demonstration file not found: {path}")
        return path
    folder = demo_dir(hand_id)
    name = name_or_path
    if name in GRASP_TYPES:
        defaults_file = folder / "defaults.yaml"
        defaults = yaml.safe_load(defaults_file.read_text()) if defaults_file.is_file() else {}
        if name not in (defaults or {}):
            raise UserError(f"hand {hand_id} has no default demonstration of type '{name}'")
        name = defaults[name]
    path = folder / f"{name}.yaml"
    if not path.is_file():
        known = ", ".join(available_demos(hand_id)) or "none"
        raise UserError(f"unknown demonstration '{name_or_path}' for hand {hand_id} (known: {known})")
    return path


def load_demonstration(name_or_path: str, hand_id: str | None = None) -> Demonstration:
    """Returns the demonstration for --demo (a name or a grasp type in hand_id's library, default
    dlr_hit_2's; or a file, which must be of hand_id when one is given); UserError on bad input."""
    path = demo_path(name_or_path, hand_id or "dlr_hit_2")
    try:
        demo = yaml_load_typed(schema=Demonstration, filename=str(path))
    except Exception as e:
        raise UserError(f"malformed demonstration {path}: {e}") from None
    if demo.grasp_type not in GRASP_TYPES:
        raise UserError(f"demonstration {path}: grasp_type must be one of {', '.join(GRASP_TYPES)}")
    if hand_id is not None and demo.hand != hand_id:
        raise UserError(
            f"demonstration {path} is of hand {demo.hand}, not {hand_id} (--hand {demo.hand}, or leave it out)"
        )
    return demo


def save_demonstration(demo: Demonstration, path: Path) -> None:
    """Writes a demonstration as YAML (through a temporary file)."""

    def pose(p: Pose) -> dict:
        return {"xyz": [float(v) for v in p.xyz], "rpy_deg": [float(v) for v in p.rpy_deg]}

    data = {
        "name": demo.name,
        "hand": demo.hand,
        "grasp_type": demo.grasp_type,
        "source": demo.source,
        "grip_fingers": list(demo.grip_fingers),
        "object_motion": [round(float(v), 4) for v in demo.object_motion],
        "object": dataclasses.asdict(demo.object),
        "recording": {
            "X_PH": pose(demo.recording.X_PH),
            "approach_distance": demo.recording.approach_distance,
            "approach_direction_H": [float(v) for v in demo.recording.approach_direction_H],
            "preshape": {k: float(v) for k, v in demo.recording.preshape.items()},
            "grip_fingers": list(demo.recording.grip_fingers),
            "closing_speed": float(demo.recording.closing_speed),
        },
        "approach": [
            {"label": p.label, "X_WH": pose(p.X_WH), "joints": {k: round(float(v), 6) for k, v in p.joints.items()}}
            | ({"X_WO": pose(p.X_WO)} if p.X_WO is not None else {})
            for p in demo.approach
        ],
    }
    header = "# A demonstrated grasp (schema: pipeline/demonstration.py). `approach` is recorded by\n"
    header += f"#   grasp-transfer record --demo {demo.name}\n"
    write_text_atomically(path, header + yaml.safe_dump(data, sort_keys=False, width=110, default_flow_style=None))


def place_frames(demo: Demonstration, model) -> tuple[np.ndarray, np.ndarray]:
    """Returns (X_WP, X_WO): the place frame P (see Recording.X_PH) and the object pose, (4, 4) each."""
    o = demo.object
    return place_on_table(model, o.rest_pose, o.xy, o.yaw_deg, what=f"demonstration {demo.name}")


def joint_vector(hand, values: dict, base: np.ndarray) -> np.ndarray:
    q = base.copy()
    for name, v in values.items():
        if name not in hand.actuated_joints:
            raise UserError(f"unknown joint '{name}' of hand {hand.id}")
        q[hand.actuated_joints.index(name)] = v
    return q


# A recording whose object moves more than this from rest until the fingers have all stopped on it
# (m, degrees) is refused: the contact models must be learned with the object at rest.
MAX_RECORDED_MOTION = (0.005, 5.0)


def record(demo: Demonstration, scenario, meshcat=None):
    """Records a demonstration's approach in simulation; returns (demonstration with approach, Execution).

    The wrist goes from the pre-grasp (recording.approach_distance back along the approach) to the
    grasp with the hand in its pre-shape; then the hand's closing controller closes the grip fingers
    gently (recording.closing_speed) until contact stops each one. h_t is the pre-grasp (wrist and
    pre-shape); h_g the wrist at the grasp and the fingers where contact stopped them, before the
    squeeze. The execution goes on to squeeze, lift and hold, so it also tells whether the grasp
    holds. Raises UserError when the hand touches nothing or the object moved more than
    MAX_RECORDED_MOTION before h_g.
    """
    hand = load_hand(demo.hand)
    model = load_object(demo.object.id)
    X_WP, X_WO = place_frames(demo, model)
    rec = demo.recording
    unknown = [f for f in rec.grip_fingers if f not in hand.closing.fingers]
    if unknown:
        raise UserError(f"demonstration {demo.name}: grip_fingers names fingers hand {hand.id} cannot close: {unknown}")
    X_WH = X_WP @ pose_matrix(rec.X_PH)
    direction = np.asarray(rec.approach_direction_H, float)
    direction /= np.linalg.norm(direction)
    X_WH_pre = X_WH.copy()
    X_WH_pre[:3, 3] -= rec.approach_distance * (X_WH[:3, :3] @ direction)
    q_open = joint_vector(hand, rec.preshape, hand.preshape_vector())
    _check_preshape_clear(demo, scenario, model, X_WO, X_WH, q_open)
    motion = GraspMotion(
        X_WH_pre=X_WH_pre, X_WH=X_WH, q_open=q_open, fingers=list(rec.grip_fingers), closing_speed=rec.closing_speed
    )
    # The closing stage lasts as long as a finger's whole travel takes at the recording's speed, so
    # that every finger reaches the object (or the end of its travel) before the squeeze.
    close_s = hand.closing.max_travel / rec.closing_speed + 0.2
    scenario = dataclasses.replace(scenario, motion=dataclasses.replace(scenario.motion, close_s=close_s))
    try:
        execution = execute_grasp(scenario, str(model.sdf_path), X_WO, motion, meshcat=meshcat)
    except UnreachableError as e:
        raise UserError(f"demonstration {demo.name}: the {e} wrist pose is out of the arm's reach") from None
    closing = execution.plan.closing
    # h_g: the last sample of the closing stage, every finger stopped by contact (or at its end).
    at_g = [s for s in execution.closing_trace if s[0] <= closing.t_squeeze + 1e-9][-1]
    _, q_g, touching, X_WO_act, X_WH_act = at_g
    # The fingers contact stopped (they hold there without pressing until the squeeze) or touching.
    stopped = set(execution.result.stopped_fingers) | set(touching)
    if not stopped:
        raise UserError(f"demonstration {demo.name}: the hand touches nothing when it closes")
    moved_m, moved_deg = pose_change(X_WO, X_WO_act)
    if moved_m > MAX_RECORDED_MOTION[0] or moved_deg > MAX_RECORDED_MOTION[1]:
        raise UserError(
            f"demonstration {demo.name}: the object moved {1000 * moved_m:.1f} mm and {moved_deg:.1f} degrees "
            f"before the fingers had all stopped on it (at most {1000 * MAX_RECORDED_MOTION[0]:.0f} mm and "
            f"{MAX_RECORDED_MOTION[1]:.0f} degrees): close more gently or place the hand better"
        )
    # Where the object and the hand actually were then: the arm's drives yield a little under
    # contact. The demonstration keeps the commanded wrist pose (what execution commands again) and
    # the object's pose relative to it as it really was, so that learning sees the true hand-object
    # relation, with the object at rest.
    X_WO_g = X_WH @ np.linalg.inv(X_WH_act) @ X_WO_act
    # The grip fingers: those that closed and were stopped by contact, or touch at h_g.
    closed = [f for f in (rec.grip_fingers or list(hand.closing.fingers)) if f in stopped]

    def point(label, X, q, X_WO=None):
        d = pose_dict(X)
        o = pose_dict(X_WO) if X_WO is not None else None
        return ApproachPoint(
            X_WO=None if o is None else Pose(xyz=o["xyz"], rpy_deg=o["rpy_deg"]),
            label=label,
            X_WH=Pose(xyz=d["xyz"], rpy_deg=d["rpy_deg"]),
            joints=dict(zip(hand.actuated_joints, map(float, q), strict=True)),
        )

    recorded = dataclasses.replace(
        demo,
        approach=[point("h_t", X_WH_pre, q_open), point("h_g", X_WH, q_g, X_WO_g)],
        grip_fingers=closed,
        object_motion=[moved_m, moved_deg],
        source="recorded in Drake simulation by grasp-transfer record "
        f"(fingers stopped by contact at h_g: {', '.join(sorted(stopped))})",
    )
    return recorded, execution


# How deep (m) the open hand may start in the object or the table at the grasp: a pre-shape that
# starts inside either pushes it before any finger closes.
MAX_PRESHAPE_PENETRATION = 0.001


def _check_preshape_clear(demo, scenario, model, X_WO, X_WH, q_open) -> None:
    """Raises UserError when the hand in its pre-shape at the grasp wrist pose lies in the object or the
    table by more than MAX_PRESHAPE_PENETRATION."""
    workcell = Workcell(scenario, str(model.sdf_path), X_WO)
    q_arm = workcell.solve_ik(X_WH, q_open, np.asarray(workcell.station.arm.home, float), None, restarts=6)
    if q_arm is None:
        raise UserError(f"demonstration {demo.name}: the grasp wrist pose is out of the arm's reach")
    for (a, b), d in workcell.distances(q_arm, q_open).items():
        if a == "hand" and b in ("object", "table") and d < -MAX_PRESHAPE_PENETRATION:
            raise UserError(
                f"demonstration {demo.name}: the open hand lies {1000 * -d:.1f} mm inside the {b} at the grasp "
                f"(at most {1000 * MAX_PRESHAPE_PENETRATION:.0f} mm): open the pre-shape or move the wrist"
            )


def execute_demonstration(demo: Demonstration, scenario, meshcat=None, **kwargs):
    """Executes a recorded demonstration as a transfer would: pre-grasp h_t, approach to h_g, the grip
    fingers closing through h_g until contact, squeeze, lift, hold. kwargs go to execute_plan.

    Returns the Execution; its result says whether the object ended at least 0.20 m up.
    """
    hand = load_hand(demo.hand)
    model = load_object(demo.object.id)
    _, X_WO = place_frames(demo, model)
    motion = GraspMotion(
        X_WH_pre=pose_matrix(demo.point("h_t").X_WH),
        X_WH=pose_matrix(demo.point("h_g").X_WH),
        q_open=demo.joints("h_t", hand),
        q_contact=demo.joints("h_g", hand),
        fingers=list(demo.grip_fingers),
    )
    return execute_grasp(scenario, str(model.sdf_path), X_WO, motion, meshcat=meshcat, **kwargs)
