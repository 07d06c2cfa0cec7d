"""Batched forward kinematics of a hand, read from a MultibodyPlant.

Joint axes and the fixed transforms between bodies are taken from the plant itself (never typed
again), so the same code serves every hand a description names. Wrist poses X_WH (n, 4, 4) and
actuated joint values (n, n_actuated) give the poses of every hand body X_WB (n, B, 4, 4), with the
coupled joints following their drivers.
"""

import dataclasses
import functools
import time

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import RevoluteJoint, WeldJoint
from pydrake.systems.framework import DiagramBuilder
from scipy.spatial.transform import Rotation

from pipeline import _compiled
from pipeline.errors import UserError
from pipeline.hand import HandDescription, check_against_plant, load_hand
from pipeline.link_surface import LinkSurfaces
from pipeline.paths import make_parser


def _as_matrix(X) -> np.ndarray:
    return np.asarray(X.GetAsMatrix4(), dtype=float)


@dataclasses.dataclass
class _Step:
    body: str  # child body name
    parent: int  # index into the body list, -1 for the base
    X_PF: np.ndarray  # (4, 4) joint's parent frame in the parent body
    X_MC: np.ndarray  # (4, 4) child body in the joint's child frame
    axis: np.ndarray | None  # (3,) revolute axis in F (= M at zero), None for a weld
    column: int  # column of the full joint vector, -1 for a weld
    A: np.ndarray = None  # (3, 4, 4) X_PF X_MC, X_PF K X_MC, X_PF K^2 X_MC (K: the axis' cross matrix)

    def __post_init__(self):
        K = np.zeros((4, 4))
        if self.axis is not None:
            x, y, z = self.axis
            K[:3, :3] = [[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]]
        self.A = np.stack([self.X_PF @ self.X_MC, self.X_PF @ K @ self.X_MC, self.X_PF @ K @ K @ self.X_MC])


class HandKinematics:
    """Forward kinematics of a hand, batched over candidates.

    Attributes:
        body_names: the hand's bodies in topological order, the base first (B of them).
        link_indices: (L,) indices into body_names of the description's links H_i.
        joint_names: every hand joint driven by a column of `full_joints` (actuated, then coupled).
        lower, upper: (n_actuated,) joint limits of the actuated joints, radians.
    """

    def __init__(self, plant, model, hand: HandDescription):
        self.hand = hand
        act = list(hand.actuated_joints)
        coupled = {c.joint: c for c in hand.coupled_joints}
        self.joint_names = act + list(coupled)
        # Coupling as a linear map: full = actuated @ C.T + offset.
        n_act, n_full = len(act), len(self.joint_names)
        self._C = np.zeros((n_full, n_act))
        self._offset = np.zeros(n_full)
        self._C[:n_act, :n_act] = np.eye(n_act)
        for k, c in enumerate(coupled.values()):
            self._C[n_act + k, act.index(c.follows)] = c.multiplier
            self._offset[n_act + k] = c.offset

        base = plant.GetBodyByName(hand.base_link, model)
        joints_by_child = {}
        for j in plant.GetJointIndices(model):
            joint = plant.get_joint(j)
            joints_by_child[joint.child_body().index()] = joint
        self.body_names = [base.name()]
        index_of = {base.index(): 0}
        self._steps: list[_Step] = []
        # Breadth-first from the base so that every parent precedes its children.
        frontier = [base.index()]
        while frontier:
            parent_index = frontier.pop(0)
            for child_index, joint in sorted(joints_by_child.items(), key=lambda kv: int(kv[0])):
                if joint.parent_body().index() != parent_index or child_index in index_of:
                    continue
                X_PF = _as_matrix(joint.frame_on_parent().GetFixedPoseInBodyFrame())
                X_CM = _as_matrix(joint.frame_on_child().GetFixedPoseInBodyFrame())
                X_MC = np.linalg.inv(X_CM)
                name = joint.name()
                if isinstance(joint, RevoluteJoint):
                    if name not in self.joint_names:
                        raise UserError(
                            f"hand {hand.id}: joint {name} is neither actuated nor coupled in the description"
                        )
                    axis, column = np.asarray(joint.revolute_axis(), float), self.joint_names.index(name)
                elif isinstance(joint, WeldJoint):
                    X_PF = X_PF @ _as_matrix(joint.X_FM())
                    axis, column = None, -1
                else:
                    raise UserError(f"hand {hand.id}: joint {name} of type {joint.type_name()} is not supported")
                index_of[child_index] = len(self.body_names)
                self.body_names.append(plant.get_body(child_index).name())
                self._steps.append(_Step(self.body_names[-1], index_of[parent_index], X_PF, X_MC, axis, column))
                frontier.append(child_index)
        missing = [n for n in hand.links if n not in self.body_names]
        if missing:
            raise UserError(f"hand {hand.id}: links not reached from {hand.base_link}: {', '.join(missing)}")
        self.link_indices = np.array([self.body_names.index(n) for n in hand.links])
        lower, upper = [], []
        for name in act:
            joint = plant.GetJointByName(name, model)
            lo, hi = joint.position_lower_limits()[0], joint.position_upper_limits()[0]
            if name in hand.joint_limits:
                lo, hi = max(lo, hand.joint_limits[name][0]), min(hi, hand.joint_limits[name][1])
            lower.append(lo)
            upper.append(hi)
        self.lower, self.upper = np.array(lower), np.array(upper)

    @property
    def n_actuated(self) -> int:
        return len(self.hand.actuated_joints)

    @property
    def n_bodies(self) -> int:
        return len(self.body_names)

    def full_joints(self, q: np.ndarray) -> np.ndarray:
        """Returns every driven joint (n, n_full) of actuated values q (n, n_actuated), coupling applied."""
        return q @ self._C.T + self._offset

    def clamp(self, q: np.ndarray) -> np.ndarray:
        """Returns actuated values (n, n_actuated) clipped to the joint limits."""
        return np.clip(q, self.lower, self.upper)

    def forward(self, X_WH: np.ndarray, q: np.ndarray) -> np.ndarray:
        """Returns X_WB: (n, B, 4, 4) poses in world of every hand body, in body_names order.

        X_WH: (n, 4, 4) poses of the hand-base frame in world; q: (n, n_actuated) actuated joints.
        """
        X_WH, full = self._batch(X_WH, q)
        # X_PC(q) = X_PF R(q) X_MC with R = I + sin(q) K + (1 - cos(q)) K^2 (Rodrigues), so each
        # joint's transform is a fixed combination A0 + sin A1 + (1 - cos) A2: one product a step,
        # in a compiled loop over configurations (pipeline._compiled).
        return _compiled.forward_batch(X_WH, full, *self.tables)

    def _batch(self, X_WH: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(X_WH (n, 4, 4), every driven joint (n, F)) contiguous, as the compiled loops read them."""
        X_WH = np.ascontiguousarray(X_WH, float)
        q = np.atleast_2d(np.asarray(q, float))
        n = X_WH.shape[0]
        if q.shape != (n, self.n_actuated):
            raise ValueError(f"q has shape {q.shape}, expected ({n}, {self.n_actuated})")
        return X_WH, np.ascontiguousarray(self.full_joints(q))

    @property
    def tables(self) -> tuple:
        """(parent (S,), column (S,), A (S, 3, 3, 4)): the kinematic steps as the compiled loops read them."""
        if getattr(self, "_tables", None) is None:
            self._tables = (
                np.array([s.parent for s in self._steps], np.int64),
                np.array([s.column for s in self._steps], np.int64),
                np.ascontiguousarray(np.stack([s.A[:, :3, :] for s in self._steps])),
            )
        return self._tables

    def links(self, X_WH: np.ndarray, q: np.ndarray) -> np.ndarray:
        """Returns X_WL: (n, L, 4, 4) poses in world of the description's links H_i."""
        X_WH, full = self._batch(X_WH, q)
        bodies = np.broadcast_to(np.asarray(self.link_indices, np.int64), (len(full), len(self.link_indices)))
        return _compiled.forward_select(X_WH, full, *self.tables, np.ascontiguousarray(bodies))

    def link_each(self, X_WH: np.ndarray, q: np.ndarray, link: np.ndarray) -> np.ndarray:
        """Returns X_WL: (n, 4, 4) the pose in world of link H_{link[i]} (an index into the
        description's links) of configuration i: links(X_WH, q)[arange(n), link], without the others."""
        X_WH, full = self._batch(X_WH, q)
        body = np.asarray(self.link_indices, np.int64)[np.asarray(link, np.int64)]
        return _compiled.forward_select(X_WH, full, *self.tables, np.ascontiguousarray(body[:, None]))[:, 0]


def make_hand_plant(hand: HandDescription):
    """Returns (plant, model) of the hand alone, its base a free body; finalised, continuous time."""
    plant = MultibodyPlant(0.0)
    (model,) = make_parser(plant).AddModels(url=hand.model_url)
    check_against_plant(hand, plant, model)
    plant.Finalize()
    return plant, model


def make_hand_geometry_plant(hand: HandDescription):
    """Returns (plant, scene_graph, model) of the hand alone with its collision geometry; finalised."""
    plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.0), DiagramBuilder())
    (model,) = make_parser(plant).AddModels(url=hand.model_url)
    check_against_plant(hand, plant, model)
    plant.Finalize()
    return plant, scene_graph, model


@dataclasses.dataclass(frozen=True)
class HandGeometry:
    """A hand's geometry plant (alone, base free, collision geometry, finalised) and what the
    pipeline reads from it: the batched kinematics and the links' collision surfaces (frame L)."""

    hand: HandDescription
    plant: object
    scene_graph: object
    model: object
    kinematics: "HandKinematics"
    surfaces: LinkSurfaces


@functools.lru_cache(maxsize=8)
def hand_geometry(hand_id: str) -> HandGeometry:
    """The HandGeometry of an installed hand, built once per process: the one accessor the learner,
    the planner and the views share (the plant is read-only; each user makes its own context)."""
    hand = load_hand(hand_id)
    plant, scene_graph, model = make_hand_geometry_plant(hand)
    surfaces = LinkSurfaces(plant, scene_graph, model, hand.links)
    return HandGeometry(hand, plant, scene_graph, model, HandKinematics(plant, model, hand), surfaces)


def drake_link_poses(plant, model, hand: HandDescription, body_names, X_WH: np.ndarray, q: np.ndarray):
    """Returns X_WB (n, B, 4, 4) by Drake's own CalcRelativeTransform, one configuration at a time.

    The reference that HandKinematics is tested and benchmarked against: a plain loop over Drake.
    """
    context = plant.CreateDefaultContext()
    base = plant.GetBodyByName(hand.base_link, model)
    names = [*hand.actuated_joints, *(c.joint for c in hand.coupled_joints)]
    joints = {name: plant.GetJointByName(name, model) for name in names}
    frames = [plant.GetBodyByName(n, model).body_frame() for n in body_names]
    world = plant.world_frame()
    out = np.empty((len(X_WH), len(frames), 4, 4))
    for i in range(len(X_WH)):
        plant.SetFreeBodyPose(context, base, RigidTransform(X_WH[i]))
        for name, value in hand.joint_values(q[i]).items():
            joints[name].set_angle(context, value)
        for b, frame in enumerate(frames):
            out[i, b] = plant.CalcRelativeTransform(context, world, frame).GetAsMatrix4()
    return out


def random_configurations(kin: HandKinematics, n: int, rng: np.random.Generator):
    """Returns (X_WH (n, 4, 4), q (n, n_actuated)): random wrist poses near the origin, joints within limits."""
    X_WH = np.tile(np.eye(4), (n, 1, 1))
    X_WH[:, :3, :3] = Rotation.random(n, random_state=rng).as_matrix()
    X_WH[:, :3, 3] = rng.uniform(-0.5, 0.5, (n, 3))
    q = rng.uniform(kin.lower, kin.upper, (n, kin.n_actuated))
    return X_WH, q


def benchmark_fk(hand: HandDescription, n: int = 1000, n_drake: int = 200, repeats: int = 5, seed: int = 0) -> dict:
    """Times HandKinematics.forward on n configurations against a loop over Drake, side by side.

    Returns {"n", "vectorised_configs_per_s", "drake_loop_configs_per_s", "ratio", "max_abs_error"}.
    The Drake loop runs n_drake configurations and is scaled per configuration.
    """
    plant, model = make_hand_plant(hand)
    kin = HandKinematics(plant, model, hand)
    rng = np.random.default_rng(seed)
    X_WH, q = random_configurations(kin, n, rng)
    vec_times, drake_times = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        ours = kin.forward(X_WH, q)
        vec_times.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        ref = drake_link_poses(plant, model, hand, kin.body_names, X_WH[:n_drake], q[:n_drake])
        drake_times.append(time.perf_counter() - t0)
    vec_rate = n / float(np.median(vec_times))
    drake_rate = n_drake / float(np.median(drake_times))
    return {
        "hand": hand.id,
        "n": n,
        "bodies": kin.n_bodies,
        "vectorised_configs_per_s": vec_rate,
        "drake_loop_configs_per_s": drake_rate,
        "ratio": vec_rate / drake_rate,
        "max_abs_error": float(np.abs(ours[:n_drake] - ref).max()),
    }
