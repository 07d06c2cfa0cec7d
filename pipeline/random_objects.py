"""Procedural novel objects with random proportions, to exercise batches on hundreds of objects.

Each object is one of a few shape families (box, cylinder, dome-topped cylinder, frustum, ellipsoid,
prism, bottle), sized for a hand with fingers about 0.1 m long: 3-9 cm across, 4-22 cm tall. Meshes are
written as OBJ files in metres, the base on z = 0; load_object makes them watertight, decomposes
them and finds their resting poses like any user mesh. The same seed gives the same objects.
"""

from pathlib import Path

import numpy as np
import trimesh
import yaml

from pipeline.files import write_text_atomically

KINDS = ("box", "cylinder", "dome", "frustum", "ellipsoid", "prism", "bottle")


def random_object(rng: np.random.Generator, kind: str | None = None):
    """Returns (kind, parameters {name: metres}, trimesh.Trimesh) of one random object."""
    kind = kind or str(rng.choice(KINDS))
    width = float(rng.uniform(0.03, 0.09))
    height = float(rng.uniform(0.04, 0.22))
    if kind == "box":
        depth = float(rng.uniform(0.02, width))
        params = {"width": width, "depth": depth, "height": height}
        mesh = trimesh.creation.box([width, depth, height])
    elif kind == "cylinder":
        params = {"diameter": width, "height": height}
        mesh = trimesh.creation.cylinder(radius=width / 2, height=height, sections=48)
    elif kind == "dome":
        # A cylinder with a hemispherical top and a flat base (a capsule would rest nowhere: it rolls).
        height = max(height, width / 2 + 0.02)
        params = {"diameter": width, "height": height}
        cap = trimesh.creation.icosphere(subdivisions=3, radius=width / 2)
        cap.apply_translation([0.0, 0.0, height - width / 2])
        body = _frustum(width / 2, width / 2, height - width / 2)
        top = cap.vertices[cap.vertices[:, 2] >= height - width / 2]
        mesh = trimesh.convex.convex_hull(np.vstack([body.vertices, top]))
    elif kind == "frustum":
        top = float(rng.uniform(0.5, 1.0)) * width
        params = {"bottom_diameter": width, "top_diameter": top, "height": height}
        mesh = _frustum(width / 2, top / 2, height)
    elif kind == "ellipsoid":
        depth = float(rng.uniform(0.6, 1.0)) * width
        height = min(height, 0.14)
        params = {"width": width, "depth": depth, "height": height}
        mesh = trimesh.creation.icosphere(subdivisions=3, radius=0.5)
        mesh.apply_scale([width, depth, height])
    elif kind == "prism":
        sides = int(rng.integers(3, 9))
        params = {"sides": sides, "diameter": width, "height": height}
        mesh = trimesh.creation.cylinder(radius=width / 2, height=height, sections=sides)
    elif kind == "bottle":
        height = max(height, 0.12)
        neck = float(rng.uniform(0.3, 0.5)) * width
        body = float(rng.uniform(0.55, 0.7)) * height
        params = {"diameter": width, "neck_diameter": neck, "height": height, "body_height": body}
        shoulder = 0.15 * height
        parts = [
            _frustum(width / 2, width / 2, body),
            _frustum(width / 2, neck / 2, shoulder, z0=body),
            _frustum(neck / 2, neck / 2, height - body - shoulder, z0=body + shoulder),
        ]
        mesh = trimesh.util.concatenate(parts)
        mesh = trimesh.convex.convex_hull(mesh) if neck > 0.9 * width else _union(parts)
    else:
        raise ValueError(f"unknown kind {kind!r} (known: {', '.join(KINDS)})")
    mesh.apply_translation([0.0, 0.0, -mesh.bounds[0, 2]])
    return kind, {k: round(v, 4) if isinstance(v, float) else v for k, v in params.items()}, mesh


def _frustum(r_bottom: float, r_top: float, height: float, z0: float = 0.0, sections: int = 48):
    a = np.linspace(0.0, 2 * np.pi, sections, endpoint=False)
    ring = np.stack([np.cos(a), np.sin(a)], axis=1)
    bottom = np.column_stack([r_bottom * ring, np.full(sections, z0)])
    top = np.column_stack([r_top * ring, np.full(sections, z0 + height)])
    pts = np.vstack([bottom, top])
    return trimesh.convex.convex_hull(pts)


def _union(parts):
    try:
        return trimesh.boolean.union(parts, engine="manifold")
    except Exception:  # no boolean engine: the pieces' hull is a fair stand-in
        return trimesh.convex.convex_hull(trimesh.util.concatenate(parts))


def write_random_objects(out: Path, count: int, seed: int = 0) -> list[Path]:
    """Writes `count` random objects as OUT/random_<seed>_<k>.obj and a manifest OUT/objects.yaml
    (each file's kind and parameters); returns the OBJ paths. Every file appears whole or not at all."""
    out = Path(out)
    rng = np.random.default_rng(seed)
    paths, manifest = [], []
    for k in range(count):
        kind, params, mesh = random_object(rng)
        path = out / f"random_{seed}_{k:04d}.obj"
        write_text_atomically(path, mesh.export(file_type="obj"))
        paths.append(path)
        manifest.append({"file": path.name, "kind": kind, **params})
    write_text_atomically(out / "objects.yaml", yaml.safe_dump({"seed": seed, "objects": manifest}, sort_keys=False))
    return paths
