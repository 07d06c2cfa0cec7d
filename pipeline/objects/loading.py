"""An object by name: a bundled id (its committed folder), a YCB SDF or a user's mesh (made watertight,
decomposed, its resting poses checked, and cached by content and by every setting that shapes the
result)."""

import dataclasses
import hashlib
import json
import math
import os
import shutil
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import trimesh
import yaml
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed

from pipeline.errors import UserError
from pipeline.files import locked, write_text_atomically
from pipeline.objects.decomposition import COACD_TIMEOUT_S, decompose
from pipeline.objects.model import Catalog, Decomposition, ObjectModel
from pipeline.objects.repair import load_mesh_file, make_watertight
from pipeline.objects.resting import stable_poses, upright_pose, verify_rest_poses
from pipeline.objects.sdf import inertia_of, write_object_folder
from pipeline.paths import models_dir, resolve_url
from pipeline.scene import SimulationConfig

# Bump when the processing or decomposition changes, so that cached results are rebuilt.
PIPELINE_VERSION = 2


def catalog() -> Catalog:
    """Returns the catalogue of bundled objects (models/objects/catalog.yaml)."""
    return yaml_load_typed(schema=Catalog, filename=str(models_dir() / "objects" / "catalog.yaml"))


def bundled_ids() -> list[str]:
    """Returns the ids of the bundled objects, in catalogue order."""
    return [o.id for o in catalog().objects]


def ycb_urls() -> list[str]:
    """Returns the package:// URLs of the YCB objects the project uses (models/objects/ycb.yaml)."""
    return list(yaml.safe_load((models_dir() / "objects" / "ycb.yaml").read_text())["objects"])


def describe(spec: str) -> dict:
    """Returns {"id", "kind", "name", "extents_m", "mass_kg"} of an object without decomposing it."""
    if spec in bundled_ids():
        meta = json.loads((models_dir() / "objects" / spec / "meta.json").read_text())
        return {
            "id": spec,
            "kind": "bundled",
            "name": meta["name"],
            "extents_m": meta["extents_m"],
            "mass_kg": meta["mass_kg"],
        }
    path = resolve_url(spec) if "://" in spec else Path(spec)
    mass, name = 0.0, path.stem
    if path.suffix.lower() == ".sdf":
        path, _, mass, name = _ycb_info(path)
    mesh = load_mesh_file(path)
    kind = "ycb" if "drake_models/ycb" in spec else "mesh"
    return {
        "id": spec,
        "kind": kind,
        "name": name,
        "extents_m": [round(float(x), 4) for x in mesh.extents],
        "mass_kg": mass,
    }


def load_folder(folder: Path, name: str, source: str, display: str, rest: str, mass: float, seconds: float, meta: dict):
    mesh = trimesh.load(str(folder / f"{name}.obj"), force="mesh")
    parts = [trimesh.load(str(p), force="mesh") for p in sorted((folder / "parts").glob("part_*.obj"))]
    if meta.get("rest_poses"):
        poses = np.asarray(meta["rest_poses"], float)
    else:
        com, _ = inertia_of(mesh, mass)
        poses = upright_pose(mesh) if rest == "upright" else stable_poses(mesh, com)
    return ObjectModel(
        id=name,
        name=display,
        source=source,
        mesh=mesh,
        parts=parts,
        sdf_path=folder / f"{name}.sdf",
        mass=mass,
        rest_poses=poses,
        decomposition_s=seconds,
    )


def rest_check_key(simulation: SimulationConfig) -> str:
    """The settings the resting poses' check depends on (plant, table and object friction), as text
    for the cache key."""
    plant = yaml_dump_typed(simulation.plant)
    return f"{plant}|{simulation.table_friction!r}|{simulation.object_friction!r}"


def settled_meta(folder: Path, name: str, rest: str, mass: float, meta: dict, simulation: SimulationConfig) -> None:
    """Computes the object's resting poses, checks them in simulation and records them in meta.json."""
    model = load_folder(folder, name, name, meta["name"], rest, mass, meta["decomposition_s"], meta)
    poses, report = verify_rest_poses(model, model.rest_poses, simulation)
    if len(poses) == 0:
        raise UserError(f"{meta.get('source', name)}: no pose found in which the object rests on the table")
    meta = dict(meta, rest_poses=np.round(poses, 9).tolist(), rest_check=report)
    write_text_atomically(folder / "meta.json", json.dumps(meta, indent=2) + "\n")


def cache_dir() -> Path:
    """Returns the folder for decompositions of user meshes and YCB objects (GRASP_TRANSFER_CACHE,
    else ~/.cache/grasp-transfer)."""
    return Path(os.environ.get("GRASP_TRANSFER_CACHE") or Path.home() / ".cache" / "grasp-transfer") / "objects"


def _safe_name(text: str) -> str:
    keep = "".join(c if c.isalnum() or c in "_-" else "_" for c in text)
    return keep.strip("_")[:48] or "object"


def _ycb_info(sdf: Path) -> tuple[Path, str, float, str]:
    """Returns (visual mesh file, its URI as written, mass, model name) read from a Drake object SDF."""
    try:
        root = ET.parse(sdf).getroot()
    except ET.ParseError as e:
        raise UserError(f"{sdf}: malformed SDF ({e})") from None
    model = root.find("model")
    uri = root.find(".//visual/geometry/mesh/uri")
    mass = root.find(".//inertial/mass")
    if model is None or uri is None:
        raise UserError(f"{sdf}: no model with a mesh visual")
    text = uri.text.strip()
    mesh_path = resolve_url(text) if "://" in text else (sdf.parent / text)
    return mesh_path, text, float(mass.text) if mass is not None else 0.0, model.get("name")


def _prepare(folder, loaded, name, spec, decomposition, mass, density, visual_uri, simulation) -> None:
    """Makes a loaded user mesh watertight, decomposes it, checks its resting poses and writes the
    cache entry `folder` (nothing half-made stays there)."""
    # Preparing takes seconds to minutes: each stage says so on stderr, with the time so far.
    t_prepare = time.perf_counter()

    def stage(what: str) -> None:
        print(f"preparing {name}: {what} ({time.perf_counter() - t_prepare:.1f} s)", file=sys.stderr, flush=True)

    stage("making the surface watertight")
    mesh = make_watertight(loaded)
    stage(f"convex decomposition (CoACD, at most {COACD_TIMEOUT_S:.0f} s a try)")
    try:
        parts, seconds = decompose(mesh, decomposition)
    except UserError as e:
        raise UserError(f"{spec}: {e}") from None
    stage(f"{len(parts)} convex parts; checking the resting poses in simulation")
    if mass <= 0:
        mass = float(mesh.volume * density)
    meta = {
        "id": name,
        "name": name,
        "source": spec,
        "mass_kg": mass,
        "extents_m": [float(x) for x in mesh.extents],
        "parts": len(parts),
        "decomposition_s": round(seconds, 2),
        "rest": "stable",
    }
    write_object_folder(folder, name, mesh, parts, mass, meta, visual_uri=visual_uri)
    try:
        settled_meta(folder, name, "stable", mass, meta, simulation)
    except BaseException:
        shutil.rmtree(folder, ignore_errors=True)  # nothing half-made stays in the cache
        raise
    stage("done")


def load_object(
    spec: str,
    scale: float = 1.0,
    density: float = 500.0,
    settings: Decomposition | None = None,
    mass: float = 0.0,
    simulation: SimulationConfig | None = None,
) -> ObjectModel:
    """Returns the ObjectModel of a bundled id, a package:// URL (SDF or mesh) or a mesh file.

    User meshes and YCB objects are made watertight, decomposed, their resting poses checked in
    simulation with `simulation`'s settings (None: SimulationConfig's defaults), and cached by
    content and by scale, mass, density and those settings; their mass comes from the SDF where it
    gives one, else `mass` (kg) when positive, else the volume times `density` (kg/m^3). Bundled
    objects ignore scale, mass and density (their catalogue fixes them, and their resting poses
    were checked when they were built).
    """
    simulation = simulation or SimulationConfig()
    if not (scale > 0 and density > 0 and mass >= 0 and all(map(math.isfinite, (scale, density, mass)))):
        raise UserError(f"scale and density must be positive and mass not negative, not {scale}, {density}, {mass}")
    ids = bundled_ids()
    if spec in ids:
        folder = models_dir() / "objects" / spec
        meta = json.loads((folder / "meta.json").read_text())
        return load_folder(
            folder, spec, spec, meta["name"], meta["rest"], meta["mass_kg"], meta["decomposition_s"], meta
        )
    if "://" in spec:
        path = resolve_url(spec)
    else:
        path = Path(spec)
        if not path.exists():
            raise UserError(f"unknown object '{spec}': not a bundled id ({', '.join(ids[:4])}, ...) nor a file")
    visual_uri, name = None, _safe_name(path.stem)
    if path.suffix.lower() in (".sdf", ".urdf"):
        mesh_path, uri, sdf_mass, name = _ycb_info(path)
        mass = sdf_mass or mass
        # Drake draws the original visual (glTF with textures; it turns glTF z-up itself).
        visual_uri = uri if "://" in uri else str(mesh_path)
        path = mesh_path
    raw = path.read_bytes() if path.is_file() else b""
    s = settings or Decomposition()
    check = rest_check_key(simulation)
    settings_text = repr((scale, dataclasses.astuple(s), PIPELINE_VERSION, path.suffix.lower(), density, mass, check))
    key = hashlib.sha256(raw + settings_text.encode()).hexdigest()[:16]
    folder = cache_dir() / f"{name}-{key}"
    meta_path = folder / "meta.json"

    def prepared() -> dict:
        meta = json.loads(meta_path.read_text()) if meta_path.is_file() else {}
        return meta if meta.get("rest_poses") else {}  # none: not prepared, or interrupted

    meta = prepared()
    if not meta:
        loaded = load_mesh_file(path, scale)  # a bad mesh fails here, before anything is written
        # One process prepares an entry at a time; the others wait, then read what it wrote.
        with locked(cache_dir() / f".{name}-{key}.lock"):
            meta = prepared()
            if not meta:
                shutil.rmtree(folder, ignore_errors=True)
                _prepare(folder, loaded, name, spec, s, mass, density, visual_uri, simulation)
                meta = prepared()
    return load_folder(folder, name, spec, meta["name"], "stable", meta["mass_kg"], meta["decomposition_s"], meta)
