"""The collision surface of each hand link: points sampled on it, and closest points to object points.

The contact model (Eq. 8) needs, for every object point near link i, the closest point a_il on the
link's surface and its distance. Links here are unions of Drake primitives (box, capsule, sphere,
cylinder), read from SceneGraph; their signed distance and closest point are computed in closed form,
vectorised over points. Meshes and convex hulls are represented by dense surface samples instead.
"""

import dataclasses

import numpy as np
import trimesh
from pydrake.geometry import Box, Capsule, Convex, Cylinder, Mesh, Sphere
from scipy.spatial import cKDTree


@dataclasses.dataclass
class CollisionShape:
    kind: str  # "box", "capsule", "sphere", "cylinder", "points"
    X_LG: np.ndarray  # (4, 4) pose of the shape frame G in the link frame L
    params: tuple  # box: half extents; capsule/cylinder: (radius, half length); sphere: (radius,)
    points: np.ndarray | None = None  # "points": (m, 3) surface samples in G
    normals: np.ndarray | None = None
    tree: cKDTree | None = None

    @property
    def area(self) -> float:
        if self.kind == "box":
            a, b, c = 2 * np.asarray(self.params)
            return 2 * (a * b + b * c + a * c)
        if self.kind == "sphere":
            return 4 * np.pi * self.params[0] ** 2
        if self.kind == "capsule":
            r, h = self.params
            return 4 * np.pi * r * r + 2 * np.pi * r * 2 * h
        if self.kind == "cylinder":
            r, h = self.params
            return 2 * np.pi * r * r + 2 * np.pi * r * 2 * h
        return float(len(self.points)) * 1e-6  # one sample per square millimetre

    def signed_distance(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Returns (d (m,), a (m, 3)): signed distance (negative inside) and closest surface point, in G."""
        if self.kind == "sphere":
            (r,) = self.params
            n = np.linalg.norm(p, axis=1)
            u = _safe_unit(p, n, np.array([0.0, 0.0, 1.0]))
            return n - r, r * u
        if self.kind == "capsule":
            r, h = self.params
            c = np.zeros_like(p)
            c[:, 2] = np.clip(p[:, 2], -h, h)
            v = p - c
            n = np.linalg.norm(v, axis=1)
            u = _safe_unit(v, n, np.array([1.0, 0.0, 0.0]))
            return n - r, c + r * u
        if self.kind == "box":
            e = np.asarray(self.params)
            q = np.abs(p) - e
            outside = np.linalg.norm(np.maximum(q, 0.0), axis=1)
            inside = np.minimum(q.max(axis=1), 0.0)
            d = outside + inside
            a = np.clip(p, -e, e)
            # Inside: push the coordinate of the nearest face out to it.
            ins = q.max(axis=1) < 0
            if ins.any():
                k = q[ins].argmax(axis=1)
                rows = np.nonzero(ins)[0]
                a[rows, k] = np.where(p[rows, k] >= 0, e[k], -e[k])
            return d, a
        if self.kind == "cylinder":
            r, h = self.params
            rho = np.linalg.norm(p[:, :2], axis=1)
            u = _safe_unit(p[:, :2], rho, np.array([1.0, 0.0]))
            dr, dz = rho - r, np.abs(p[:, 2]) - h
            outside = np.linalg.norm(np.stack([np.maximum(dr, 0), np.maximum(dz, 0)], 1), axis=1)
            d = outside + np.minimum(np.maximum(dr, dz), 0.0)
            # Outside: clamp radially and axially. Inside: move to the nearer of side and cap.
            a = np.stack([p[:, 0], p[:, 1], np.clip(p[:, 2], -h, h)], 1)
            inside = (dr <= 0) & (dz <= 0)
            to_side = (dr > 0) | (inside & (dr >= dz))
            to_cap = inside & (dr < dz)
            a[to_side, :2] = r * u[to_side]
            a[to_cap, 2] = np.where(p[to_cap, 2] >= 0, h, -h)
            return d, a
        # Sampled surface: unsigned distance to the nearest sample, signed by its normal.
        dist, idx = self.tree.query(p)
        sign = np.sign(np.einsum("ij,ij->i", p - self.points[idx], self.normals[idx]))
        return np.where(sign < 0, -dist, dist), self.points[idx]

    def sample(self, n: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """Returns (points (n, 3), outward normals (n, 3)) uniform on the shape's surface, in G."""
        if self.kind == "points":
            k = rng.integers(0, len(self.points), n)
            return self.points[k], self.normals[k]
        if self.kind == "sphere":
            u = _random_unit(n, rng)
            return self.params[0] * u, u
        if self.kind == "box":
            e = np.asarray(self.params)
            areas = np.array([e[1] * e[2], e[0] * e[2], e[0] * e[1]]).repeat(2)
            face = rng.choice(6, n, p=areas / areas.sum())
            axis, sign = face // 2, np.where(face % 2 == 0, 1.0, -1.0)
            p = rng.uniform(-e, e, (n, 3))
            p[np.arange(n), axis] = sign * e[axis]
            normal = np.zeros((n, 3))
            normal[np.arange(n), axis] = sign
            return p, normal
        r, h = self.params
        if self.kind == "capsule":
            side_area, end_area = 2 * np.pi * r * 2 * h, 4 * np.pi * r * r
        else:
            side_area, end_area = 2 * np.pi * r * 2 * h, 2 * np.pi * r * r
        on_side = rng.random(n) < side_area / (side_area + end_area)
        p, normal = np.empty((n, 3)), np.empty((n, 3))
        m = on_side.sum()
        theta = rng.uniform(0, 2 * np.pi, m)
        normal[on_side] = np.stack([np.cos(theta), np.sin(theta), np.zeros(m)], 1)
        p[on_side] = r * normal[on_side]
        p[on_side, 2] = rng.uniform(-h, h, m)
        k = n - m
        if self.kind == "capsule":
            u = _random_unit(k, rng)
            normal[~on_side] = u
            p[~on_side] = r * u + np.where(u[:, 2:] >= 0, 1.0, -1.0) * np.array([0, 0, h])
        else:
            rad = r * np.sqrt(rng.random(k))
            theta = rng.uniform(0, 2 * np.pi, k)
            sign = np.where(rng.random(k) < 0.5, 1.0, -1.0)
            p[~on_side] = np.stack([rad * np.cos(theta), rad * np.sin(theta), sign * h], 1)
            normal[~on_side] = np.stack([np.zeros(k), np.zeros(k), sign], 1)
        return p, normal


def _safe_unit(v, n, fallback):
    u = np.empty_like(v)
    ok = n > 1e-12
    u[ok] = v[ok] / n[ok, None]
    u[~ok] = fallback
    return u


def _random_unit(n, rng):
    u = rng.normal(size=(n, 3))
    return u / np.linalg.norm(u, axis=1, keepdims=True)


def _transform(X, p):
    return p @ X[:3, :3].T + X[:3, 3]


def _inverse_transform(X, p):
    return (p - X[:3, 3]) @ X[:3, :3]


class LinkSurfaces:
    """The collision surfaces of a hand's links, in each link's own frame L.

    names: the link names, in the order given; shapes per link are read from SceneGraph.
    """

    def __init__(self, plant, scene_graph, model, link_names: list[str], mesh_samples: int = 4000):
        inspector = scene_graph.model_inspector()
        self.names = list(link_names)
        # Per link, its collision shapes in L (what the optimiser's probes are built from).
        self.shapes: list[list[CollisionShape]] = []
        for name in self.names:
            body = plant.GetBodyByName(name, model)
            shapes = []
            for gid in plant.GetCollisionGeometriesForBody(body):
                shape = inspector.GetShape(gid)
                X_LG = inspector.GetPoseInFrame(gid).GetAsMatrix4()
                if isinstance(shape, Box):
                    shapes.append(
                        CollisionShape("box", X_LG, (shape.width() / 2, shape.depth() / 2, shape.height() / 2))
                    )
                elif isinstance(shape, Capsule):
                    shapes.append(CollisionShape("capsule", X_LG, (shape.radius(), shape.length() / 2)))
                elif isinstance(shape, Sphere):
                    shapes.append(CollisionShape("sphere", X_LG, (shape.radius(),)))
                elif isinstance(shape, Cylinder):
                    shapes.append(CollisionShape("cylinder", X_LG, (shape.radius(), shape.length() / 2)))
                elif isinstance(shape, (Mesh, Convex)):
                    mesh = trimesh.load(shape.filename(), force="mesh")
                    mesh.apply_scale(shape.scale3() if hasattr(shape, "scale3") else shape.scale())
                    if isinstance(shape, Convex):
                        mesh = mesh.convex_hull
                    pts, face = trimesh.sample.sample_surface_even(mesh, mesh_samples, seed=0)
                    normals = mesh.face_normals[face]
                    shapes.append(CollisionShape("points", X_LG, (), pts, normals, cKDTree(pts)))
                else:
                    raise ValueError(f"link {name}: collision shape {type(shape).__name__} is not supported")
            self.shapes.append(shapes)

    def __len__(self) -> int:
        return len(self.names)

    def signed_distance(self, link: int, p_LQ: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Returns (d (m,), p_LA (m, 3)): signed distance from points p_LQ (m, 3) to link `link`'s surface
        (negative inside) and the closest point on it, both in the link frame L."""
        p_LQ = np.asarray(p_LQ, float).reshape(-1, 3)
        best_d = np.full(len(p_LQ), np.inf)
        best_a = np.zeros_like(p_LQ)
        for s in self.shapes[link]:
            d, a = s.signed_distance(_inverse_transform(s.X_LG, p_LQ))
            better = d < best_d
            best_d[better] = d[better]
            best_a[better] = _transform(s.X_LG, a[better])
        return best_d, best_a

    def sample_points(self, link: int, n: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """Returns (p_LS (n', 3), n_L (n', 3)): points on the link's outer surface and outward normals,
        in L. Samples inside another shape of the same link are dropped, so n' <= n."""
        shapes = self.shapes[link]
        if not shapes:
            return np.zeros((0, 3)), np.zeros((0, 3))
        areas = np.array([s.area for s in shapes])
        counts = rng.multinomial(n, areas / areas.sum())
        pts, nrm = [], []
        for k, (s, m) in enumerate(zip(shapes, counts, strict=False)):
            p, nv = s.sample(int(m), rng)
            p, nv = _transform(s.X_LG, p), nv @ s.X_LG[:3, :3].T
            # Drop samples inside or on another shape of the link: they are not on the outer surface.
            keep = np.ones(len(p), bool)
            for j, other in enumerate(shapes):
                if j != k:
                    d, _ = other.signed_distance(_inverse_transform(other.X_LG, p))
                    keep &= d > 1e-7
            pts.append(p[keep])
            nrm.append(nv[keep])
        p, nv = np.concatenate(pts), np.concatenate(nrm)
        return p, nv
