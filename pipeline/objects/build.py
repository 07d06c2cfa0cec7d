"""Building the bundled objects from models/objects/catalog.yaml into models/objects/<id>/ (committed):
``python -m pipeline.objects [ids] [--sdf-only]``."""

import argparse
import json

import trimesh

from pipeline.objects.decomposition import decompose
from pipeline.objects.loading import catalog, settled_meta
from pipeline.objects.model import Decomposition, ObjectSpec
from pipeline.objects.repair import make_watertight
from pipeline.objects.sdf import sdf_for, write_object_folder
from pipeline.objects.shapes import SHAPES
from pipeline.paths import models_dir
from pipeline.scene import SimulationConfig


def build_bundled(spec: ObjectSpec, settings: Decomposition | None = None) -> dict:
    """Builds one bundled object into models/objects/<id>/; returns its meta data."""
    built = SHAPES[spec.shape](spec.dims)
    # Shapes of revolution bring their own exact convex parts; the rest go through CoACD.
    mesh, parts = built if isinstance(built, tuple) else (built, None)
    mesh = make_watertight(mesh)
    if parts is None:
        parts, seconds = decompose(mesh, settings)
    else:
        seconds = 0.0
    mass = float(mesh.volume * spec.density)
    if spec.rest == "upright":
        if abs(mesh.bounds[0, 2]) > 1e-6:
            raise ValueError(f"{spec.id}: an upright shape must be built resting on z = 0")
    meta = {
        "id": spec.id,
        "name": spec.name,
        "mass_kg": round(mass, 4),
        "volume_m3": float(mesh.volume),
        "extents_m": [round(float(x), 4) for x in mesh.extents],
        "parts": len(parts),
        "decomposition_s": round(seconds, 2),
        "rest": spec.rest,
    }
    folder = models_dir() / "objects" / spec.id
    write_object_folder(folder, spec.id, mesh, parts, mass, meta)
    settled_meta(folder, spec.id, spec.rest, mass, meta, SimulationConfig())
    return json.loads((folder / "meta.json").read_text())


def main(argv: list[str] | None = None) -> int:
    """Regenerates the bundled objects (all, or the ids given)."""
    parser = argparse.ArgumentParser(description="Regenerate the bundled objects in models/objects/")
    parser.add_argument("ids", nargs="*", help="object ids (default: all)")
    parser.add_argument("--sdf-only", action="store_true", help="rewrite the SDFs from the committed meshes and parts")
    args = parser.parse_args(argv)
    specs = [o for o in catalog().objects if not args.ids or o.id in args.ids]
    if args.sdf_only:
        for spec in specs:
            folder = models_dir() / "objects" / spec.id
            meta = json.loads((folder / "meta.json").read_text())
            mesh = trimesh.load(str(folder / f"{spec.id}.obj"), force="mesh")
            uris = [f"parts/{p.name}" for p in sorted((folder / "parts").glob("part_*.obj"))]
            (folder / f"{spec.id}.sdf").write_text(sdf_for(spec.id, mesh, meta["mass_kg"], uris, None))
        return 0
    total = 0.0
    for spec in specs:
        meta = build_bundled(spec)
        total += meta["decomposition_s"]
        print(
            f"{spec.id:<16} {meta['mass_kg']:.3f} kg  {' x '.join(f'{x:.3f}' for x in meta['extents_m'])} m  "
            f"{meta['parts']:>2} parts  {meta['decomposition_s']:.1f} s"
        )
    print(f"decomposition: {total:.1f} s in all")
    return 0
