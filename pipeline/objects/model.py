"""The types of the objects stage: an object as the pipeline uses it (ObjectModel), the bundled
catalogue's entries, the convex decomposition's settings and how a user's mesh gets its size and mass."""

import dataclasses
from pathlib import Path

import numpy as np


@dataclasses.dataclass
class ObjectSpec:
    # Short id on the command line.
    id: str = ""
    # Human-readable name.
    name: str = ""
    # Shape builder (a key of SHAPES).
    shape: str = ""
    # The builder's parameters, metres.
    dims: dict[str, float] = dataclasses.field(default_factory=dict)
    # Density for mass and inertia, kg/m^3.
    density: float = 1000.0
    # "upright" (rests on the face it was built on) or "stable" (most probable stable pose).
    rest: str = "upright"


@dataclasses.dataclass
class Catalog:
    # The bundled objects.
    objects: list[ObjectSpec] = dataclasses.field(default_factory=list)


@dataclasses.dataclass
class Decomposition:
    """Settings of the convex decomposition (CoACD)."""

    # Concavity threshold (CoACD's `threshold`): lower gives more, tighter parts.
    threshold: float = 0.04
    # Upper bound on the number of convex parts (-1: none).
    max_parts: int = 24
    # CoACD's preprocessing voxel resolution.
    preprocess_resolution: int = 50
    # Monte Carlo tree search effort.
    mcts_iterations: int = 100
    mcts_nodes: int = 20
    mcts_max_depth: int = 3
    # Seed of CoACD's randomness.
    seed: int = 0


@dataclasses.dataclass
class UserMeshConfig:
    """How a user's mesh file becomes an object (bundled and YCB objects bring their own size and
    mass): the scenario's `user_mesh`, and --scale, --mass, --density on the command line."""

    # Factor from the file's units to metres (a file in millimetres: 0.001).
    scale: float = 1.0
    # Mass (kg); 0: the watertight volume times `density`.
    mass_kg: float = 0.0
    # Density (kg/m^3) that gives the mass when mass_kg is 0 (household plastic, card and glass
    # containers with air inside: a few hundred).
    density: float = 500.0

    def options(self) -> dict:
        """load_object's keyword arguments."""
        return {"scale": self.scale, "density": self.density, "mass": self.mass_kg}


@dataclasses.dataclass
class ObjectModel:
    """A graspable object: its surface, its collision parts, its physics model and resting poses.

    mesh: watertight trimesh in the object frame O; parts: convex trimeshes in O; sdf_path: the
    physics model (one body whose frame is O); rest_poses: (k, 4, 4) X_WO that rest it on the
    table top (z = 0), most probable first.
    """

    id: str
    name: str
    source: str
    mesh: object
    parts: list
    sdf_path: Path
    mass: float
    rest_poses: np.ndarray
    decomposition_s: float = 0.0

    @property
    def extents(self) -> np.ndarray:
        """(3,) size of the axis-aligned box of the object at its first resting pose, metres."""
        m = self.mesh.copy()
        m.apply_transform(self.rest_poses[0])
        return m.extents
