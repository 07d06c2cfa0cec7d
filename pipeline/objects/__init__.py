"""Objects to grasp: the bundled stand-ins, Drake's YCB objects and any user mesh, all made graspable.

Every object becomes an ObjectModel: a watertight surface mesh in the object frame O (what the
planner's clouds are sampled from), a convex decomposition of it (CoACD; what the physics collides
with, so a mug's inside or a handle's hole stays open), an SDF with mass and inertia, and its
stable resting poses on the table. The bundled objects are built in code from
models/objects/catalog.yaml and committed (``python -m pipeline.objects`` regenerates them); YCB
objects and user meshes are decomposed on first use and cached by content.

An object is named by a bundled id (``mug_1``), a package:// URL (of an SDF or a mesh), or a mesh
file (.obj, .stl, .ply, .gltf, .glb; metres unless scaled).

The package, one module per job, in the order of the data flow: model (the types), repair (reading
a mesh file, making it watertight), shapes (the bundled stand-ins), decomposition (CoACD), sdf (the
physics model's text and folder), resting (stable poses, checked in simulation), loading (an object
by name, the cache), clouds (points on the surface), build (the bundled set). This module gathers
what the rest of the pipeline uses.
"""

from pipeline.objects.clouds import object_cloud, parts_signed_distance, sample_surface_with_normals
from pipeline.objects.decomposition import decompose
from pipeline.objects.loading import bundled_ids, cache_dir, catalog, describe, load_object, ycb_urls
from pipeline.objects.model import Decomposition, ObjectModel, ObjectSpec, UserMeshConfig
from pipeline.objects.repair import MIN_THICKNESS_M, make_watertight
from pipeline.objects.sdf import cylinder_sdf, object_sdf

__all__ = [
    "MIN_THICKNESS_M",
    "Decomposition",
    "ObjectModel",
    "ObjectSpec",
    "UserMeshConfig",
    "bundled_ids",
    "cache_dir",
    "catalog",
    "cylinder_sdf",
    "decompose",
    "describe",
    "load_object",
    "make_watertight",
    "object_cloud",
    "object_sdf",
    "parts_signed_distance",
    "sample_surface_with_normals",
    "ycb_urls",
]
