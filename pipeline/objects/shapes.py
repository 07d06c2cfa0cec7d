"""The bundled stand-ins' shapes, built in the object frame with z up and the resting face at z = 0
(models/objects/catalog.yaml names a builder of SHAPES and its dimensions, metres)."""

import math

import numpy as np
import trimesh

from pipeline.objects.repair import union


def _revolve(profile, sections: int = 64):
    """Returns the watertight solid of revolution about z of a closed (r, z) profile that starts
    and ends on the axis."""
    mesh = trimesh.creation.revolve(np.asarray(profile, float), sections=sections)
    mesh.merge_vertices()
    mesh.fix_normals()
    return mesh


def _revolved_parts(quads, sections: int = 36) -> list:
    """Returns convex parts of a solid of revolution: each convex (r, z) polygon of `quads`, swept
    over `sections` equal sectors, as the hull of its corners at the sector's two bounding angles.

    Each part's faces are chords of the true surface, off it by r (1 - cos(pi / sections)) at most
    (0.15 mm at r = 4 cm with 36 sectors), far closer than a general decomposition gets on a thin
    curved shell.
    """
    parts = []
    angles = np.linspace(0, 2 * np.pi, sections + 1)
    for quad in quads:
        q = np.asarray(quad, float)
        for a0, a1 in zip(angles[:-1], angles[1:], strict=True):
            pts = [(r * math.cos(a), r * math.sin(a), z) for a in (a0, a1) for r, z in q]
            parts.append(trimesh.Trimesh(np.array(pts)).convex_hull)
    return parts


def _tube_parts(path: np.ndarray, radius: float) -> list:
    """Returns convex parts of a tube swept along the polyline `path` (n, 3): the hulls of rings at
    consecutive points, so the parts follow the same polyline as the swept mesh."""
    rings, tangents = [], []
    for k in range(len(path)):
        t = path[min(k + 1, len(path) - 1)] - path[max(k - 1, 0)]
        t /= np.linalg.norm(t)
        u = np.cross(t, [0.0, 1.0, 0.0] if abs(t[1]) < 0.9 else [1.0, 0.0, 0.0])
        u /= np.linalg.norm(u)
        v = np.cross(t, u)
        a = np.linspace(0, 2 * np.pi, 16, endpoint=False)
        rings.append(path[k] + radius * (np.cos(a)[:, None] * u + np.sin(a)[:, None] * v))
        tangents.append(t)
    # Neighbouring pieces overlap by `lap` along the path, so that their union is one solid
    # (pieces that only touch at a shared ring would leave a seam of non-manifold edges).
    lap = 0.05 * radius
    parts = []
    for k in range(len(path) - 1):
        r0 = rings[k] - (lap * tangents[k] if k > 0 else 0.0)
        r1 = rings[k + 1] + (lap * tangents[k + 1] if k + 1 < len(path) - 1 else 0.0)
        parts.append(trimesh.Trimesh(np.concatenate([r0, r1])).convex_hull)
    return parts


def _handle(d, x_wall: float, wall: float, z_mid: float, kind: int):
    """Returns (mesh, parts) of a handle swept along a C-shaped path in the x-z plane, its ends in
    the middle of the wall whose outer face is at x_wall (so nothing pokes into the cup).

    kind 1: a round loop (a half ellipse); kind 2: a squarer loop with straight top and bottom.
    """
    span, reach, t = d["handle_span"], d["handle_reach"], d["handle_thickness"]
    x0 = x_wall - 0.5 * wall
    if kind == 1:
        a = np.linspace(-np.pi / 2, np.pi / 2, 17)
        path = np.stack([x0 + (reach + 0.5 * t) * np.cos(a), np.zeros_like(a), z_mid + 0.5 * span * np.sin(a)], 1)
    else:
        r = 0.35 * min(span, reach)
        pts = []
        for cx, cz, a0 in (
            (x0 + reach - r, z_mid - span / 2 + r, -np.pi / 2),
            (x0 + reach - r, z_mid + span / 2 - r, 0.0),
        ):
            a = np.linspace(a0, a0 + np.pi / 2, 6)
            pts.append(np.stack([cx + r * np.cos(a), np.zeros_like(a), cz + r * np.sin(a)], 1))
        bottom = np.array([[x0, 0.0, z_mid - span / 2]])
        top = np.array([[x0, 0.0, z_mid + span / 2]])
        path = np.concatenate([bottom, pts[0], pts[1], top])
    # The handle's surface is the union of its convex parts, so the two agree by construction.
    parts = _tube_parts(path, 0.5 * t)
    return union(parts), parts


def _cup(d):
    """Mugs, glasses, tea cups: a shell of revolution (open top, solid base), optionally a handle."""
    rb, rt, h, w, base = d["r_bottom"], d["r_top"], d["height"], d["wall"], d["base"]
    # Inner wall follows the outer one, `w` inwards.
    rob = rb + (rt - rb) * base / h
    rib = rob - w
    profile = [(0, 0), (rb, 0), (rt, h), (rt - w, h), (rib, base), (0, base)]
    body = _revolve(profile)
    # Convex parts: the base (a frustum) and the wall, sector by sector.
    parts = [_revolve([(0, 0), (rb, 0), (rob, base), (0, base)]).convex_hull]
    parts += _revolved_parts([[(rob, base), (rt, h), (rt - w, h), (rib, base)]])
    kind = int(d.get("handle", 0))
    if not kind:
        return body, parts
    z_mid = 0.5 * h + 0.03 * h
    r_at = rb + (rt - rb) * z_mid / h
    handle, handle_parts = _handle(d, r_at, w, z_mid, kind)
    return union([body, handle]), parts + handle_parts


def _bottle(d):
    """Bottles and spray tins: a solid of revolution with a shoulder, a neck and a cap."""
    r, h, s, rn, ch = d["radius"], d["height"], d["shoulder"], d["neck_radius"], d["cap_height"]
    e = 0.004  # rounded bottom edge
    profile = [(0, 0), (r - e, 0), (r, e), (r, s)]
    for a in np.linspace(0, np.pi / 2, 8)[1:]:  # shoulder, a quarter ellipse to the neck
        profile.append((rn + (r - rn) * math.cos(a), s + (h - ch - s) * math.sin(a)))
    profile += [(rn + 0.001, h - ch), (rn + 0.001, h), (0, h)]
    return _revolve(profile)


def _cylinder(d):
    """Tubes, moisturiser and anti-perspirant: a cylinder with a cap of its own radius on top."""
    r, h, rc, hc = d["radius"], d["height"], d["cap_radius"], d["cap_height"]
    e = 0.002
    profile = [(0, 0), (r - e, 0), (r, e), (r, h - hc), (rc, h - hc), (rc, h - e), (rc - e, h), (0, h)]
    return _revolve(profile, sections=48)


def _box(d):
    m = trimesh.creation.box([d["x"], d["y"], d["z"]])
    m.apply_translation([0, 0, d["z"] / 2])
    return m


def _stadium(d):
    """A tin with rounded ends: the hull of two cylinders."""
    L, W, H = d["length"], d["width"], d["height"]
    ends = []
    for x in (-(L - W) / 2, (L - W) / 2):
        c = trimesh.creation.cylinder(radius=W / 2, height=H, sections=48)
        c.apply_translation([x, 0, H / 2])
        ends.append(c)
    return trimesh.util.concatenate(ends).convex_hull


def _tube(d):
    """A toothpaste tube: an elliptical end tapering to a flat seal, with a cap; built lying flat."""
    L, W, T, seal = d["length"], d["width"], d["thickness"], d["seal"]
    a = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    ellipse = np.stack([np.zeros_like(a), 0.5 * W * np.cos(a), 0.5 * T * np.sin(a)], 1)
    flat = np.array([[L, y, z] for y in (-W / 2 * 1.05, W / 2 * 1.05) for z in (-seal / 2, seal / 2)])
    body = trimesh.Trimesh(np.concatenate([ellipse, flat])).convex_hull
    cap = trimesh.creation.cylinder(radius=d["cap_radius"], height=d["cap_length"], sections=32)
    cap.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [0, 1, 0]))
    cap.apply_translation([-d["cap_length"] / 2 + 0.002, 0, 0])
    m = union([body, cap])
    m.apply_translation([0, 0, -m.bounds[0, 2]])
    return m


def _stapler(d):
    """A stapler: a base plate, a hinge block and an arm rising slightly from the hinge."""
    L, W, H = d["length"], d["width"], d["height"]
    base = trimesh.creation.box([L, W, 0.3 * H])
    base.apply_translation([0, 0, 0.15 * H])
    hinge = trimesh.creation.box([0.2 * L, 0.8 * W, 0.8 * H])
    hinge.apply_translation([-0.4 * L, 0, 0.4 * H])
    arm = trimesh.creation.box([0.95 * L, 0.75 * W, 0.35 * H])
    tilt = trimesh.transformations.rotation_matrix(-0.06, [0, 1, 0])
    arm.apply_transform(tilt)
    arm.apply_translation([0.0, 0, 0.72 * H])
    m = union([base, hinge, arm])
    m.apply_translation([0, 0, -m.bounds[0, 2]])
    return m


def _bowl(d):
    """A bowl: a spherical-cap shell on a flat foot."""
    R, H, w, rb = d["radius"], d["height"], d["wall"], d["base_radius"]
    outer = []
    for a in np.linspace(0, np.pi / 2, 16):
        outer.append((rb + (R - rb) * math.sin(a), H * (1 - math.cos(a))))
    inner = [(max(r - w, 0.0), max(z, w)) for r, z in reversed(outer)]
    profile = [(0, 0), *outer, (outer[-1][0] - w, H), *inner[1:], (0, w)]
    mesh = _revolve(profile)
    # Convex parts: the foot, then the wall in a few bands of the profile, sector by sector.
    parts = [_revolve([(0, 0), (rb, 0), (rb - w, w), (0, w)]).convex_hull]
    inner_fwd = inner[::-1]
    bands = [0, 3, 6, 9, 12, 15]
    quads = [[outer[i], outer[j], inner_fwd[j], inner_fwd[i]] for i, j in zip(bands[:-1], bands[1:], strict=True)]
    parts += _revolved_parts(quads, sections=32)
    return mesh, parts


def _open_box(d):
    """An open-topped box (a cutlery holder)."""
    x, y, z, w = d["x"], d["y"], d["z"], d["wall"]
    outer = trimesh.creation.box([x, y, z])
    outer.apply_translation([0, 0, z / 2])
    inner = trimesh.creation.box([x - 2 * w, y - 2 * w, z])
    inner.apply_translation([0, 0, z / 2 + w])
    return trimesh.boolean.difference([outer, inner], engine="manifold")


SHAPES = {
    "cup": _cup,
    "bottle": _bottle,
    "cylinder": _cylinder,
    "box": _box,
    "stadium": _stadium,
    "tube": _tube,
    "stapler": _stapler,
    "bowl": _bowl,
    "open_box": _open_box,
}
