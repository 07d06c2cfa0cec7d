"""Writes the SDF files of the hands and arms from their kinematic parameter files.

The numbers live once, in models/hands/<hand>.kinematics.yaml and models/arms/<arm>.kinematics.yaml;
this module turns them into sdf/<name>.sdf with primitive geometry (boxes, capsules, cylinders) and
inertias computed from the masses. ``python -m pipeline.modelgen`` rewrites the committed files and
``python -m pipeline.modelgen --check`` fails if they differ from what the parameters give.

Run from a source checkout: the generated files are committed, an installed package only reads them.
"""

import argparse
import dataclasses
import math
import sys
from pathlib import Path

from pydrake.common.yaml import yaml_load_typed

from pipeline.paths import models_dir, sdf_dir

# ----------------------------------------------------------------------------------------------
# Parameter schemas


@dataclasses.dataclass
class PalmBox:
    # Name of the box geometry.
    name: str = ""
    # Centre of the box in the hand-base frame H, metres.
    center: list[float] = dataclasses.field(default_factory=lambda: [0.0, 0.0, 0.0])
    # Full extents of the box along x, y, z of H, metres.
    size: list[float] = dataclasses.field(default_factory=lambda: [0.0, 0.0, 0.0])


@dataclasses.dataclass
class PalmParams:
    # Mass of the palm body (boxes and adapter together), kg.
    mass: float = 0.5
    # Boxes that make up the palm, in H.
    boxes: list[PalmBox] = dataclasses.field(default_factory=list)
    # Length of the wrist adapter cylinder below z = 0 of H, metres.
    adapter_length: float = 0.0
    # Radius of the wrist adapter cylinder, metres.
    adapter_radius: float = 0.04


@dataclasses.dataclass
class FingerParams:
    # Phalanx lengths J1->J2, J2->J3, J3->tip, metres.
    lengths: list[float] = dataclasses.field(default_factory=lambda: [0.05, 0.03, 0.03])
    # Masses of the proximal, middle and distal phalanges, kg.
    masses: list[float] = dataclasses.field(default_factory=lambda: [0.04, 0.03, 0.02])
    # Capsule radii of the proximal, middle and distal phalanges, metres.
    radii: list[float] = dataclasses.field(default_factory=lambda: [0.01, 0.01, 0.01])
    # Mass of the small link between J0 and J1, kg.
    knuckle_mass: float = 0.01
    # Fingertip reference in the distal frame: along the phalanx, towards the palm side.
    tip_offset: list[float] = dataclasses.field(default_factory=lambda: [0.03, 0.0])
    # Joint limits in degrees: j0 abduction, j1 proximal, j2 middle (and the coupled distal).
    limits_deg: dict[str, list[float]] = dataclasses.field(default_factory=dict)
    # Joint velocity limit, rad/s.
    velocity_limit: float = 3.0
    # Joint effort limit, N m.
    effort_limit: float = 2.0
    # Viscous joint damping, N m s / rad.
    damping: float = 0.005


@dataclasses.dataclass
class FingerBase:
    # Finger name, used as the prefix of its links and joints.
    name: str = ""
    # Position of the finger base in H, metres.
    xyz: list[float] = dataclasses.field(default_factory=lambda: [0.0, 0.0, 0.0])
    # Roll, pitch, yaw of the finger base in H, radians.
    rpy: list[float] = dataclasses.field(default_factory=lambda: [0.0, 0.0, 0.0])


@dataclasses.dataclass
class HandKinematicsParams:
    # Model name written into the SDF.
    name: str = ""
    # The palm.
    palm: PalmParams = dataclasses.field(default_factory=PalmParams)
    # The finger module, shared by every finger.
    finger: FingerParams = dataclasses.field(default_factory=FingerParams)
    # Where each finger module sits on the palm.
    fingers: list[FingerBase] = dataclasses.field(default_factory=list)


@dataclasses.dataclass
class ArmKinematicsParams:
    # Model name written into the SDF.
    name: str = ""
    # Height of each joint above the previous one (J1 above the base), metres.
    segments: list[float] = dataclasses.field(default_factory=list)
    # Distance from the last joint to the flange face, metres.
    flange_offset: float = 0.0
    # Axis of each joint, "y" or "z" of the link frames (aligned with the base at zero).
    axes: list[str] = dataclasses.field(default_factory=list)
    # Symmetric joint limits, degrees.
    limits_deg: list[float] = dataclasses.field(default_factory=list)
    # Joint velocity limits, degrees per second.
    velocity_limits_deg: list[float] = dataclasses.field(default_factory=list)
    # Joint torque limits, N m.
    effort_limits: list[float] = dataclasses.field(default_factory=list)
    # Masses of the base and the seven links, kg.
    masses: list[float] = dataclasses.field(default_factory=list)
    # Capsule radii of the base and the seven links, metres.
    radii: list[float] = dataclasses.field(default_factory=list)
    # Viscous joint damping, N m s / rad.
    damping: float = 0.5


# ----------------------------------------------------------------------------------------------
# SDF writing helpers


def _f(x: float) -> str:
    """Formats a number compactly and reproducibly."""
    s = f"{x:.9g}"
    return "0" if s == "-0" else s


def _vec(v) -> str:
    return " ".join(_f(x) for x in v)


def _cylinder_inertia(m: float, r: float, length: float, axis: str) -> tuple[float, float, float]:
    """Principal moments (ixx, iyy, izz) of a solid cylinder about its centre, axis along `axis`."""
    i_axis = 0.5 * m * r * r
    i_perp = m * (3 * r * r + length * length) / 12.0
    return {
        "x": (i_axis, i_perp, i_perp),
        "y": (i_perp, i_axis, i_perp),
        "z": (i_perp, i_perp, i_axis),
    }[axis]


def _box_inertia(m: float, size) -> tuple[float, float, float]:
    x, y, z = size
    return (m * (y * y + z * z) / 12, m * (x * x + z * z) / 12, m * (x * x + y * y) / 12)


def _inertial(m: float, com, moments) -> str:
    ixx, iyy, izz = moments
    return (
        f"      <inertial>\n"
        f"        <pose>{_vec(com)} 0 0 0</pose>\n"
        f"        <mass>{_f(m)}</mass>\n"
        f"        <inertia><ixx>{_f(ixx)}</ixx><ixy>0</ixy><ixz>0</ixz>"
        f"<iyy>{_f(iyy)}</iyy><iyz>0</iyz><izz>{_f(izz)}</izz></inertia>\n"
        f"      </inertial>\n"
    )


def _geometry(kind: str, name: str, pose, shape: str, color: str, collide: bool = True) -> str:
    """A visual (and collision, when `collide`) element pair of the same shape and pose."""
    out = (
        f'      <visual name="{name}_visual">\n'
        f"        <pose>{_vec(pose)}</pose>\n"
        f"        <geometry>{shape}</geometry>\n"
        f"        <material><diffuse>{color}</diffuse></material>\n"
        f"      </visual>\n"
    )
    if collide:
        out += (
            f'      <collision name="{name}_collision">\n'
            f"        <pose>{_vec(pose)}</pose>\n"
            f"        <geometry>{shape}</geometry>\n"
            f"      </collision>\n"
        )
    return out


def _capsule_x(length: float, radius: float) -> tuple[list[float], str]:
    """Pose and shape of a capsule whose segment runs from the origin to (length, 0, 0)."""
    pose = [length / 2, 0, 0, 0, math.pi / 2, 0]
    shape = f"<capsule><radius>{_f(radius)}</radius><length>{_f(length)}</length></capsule>"
    return pose, shape


def _collision_filter(name: str, members: list[str]) -> str:
    body = "".join(f"    <drake:member>{m}</drake:member>\n" for m in members)
    return (
        f'    <drake:collision_filter_group name="{name}">\n{body}'
        f"    <drake:ignored_collision_filter_group>{name}</drake:ignored_collision_filter_group>\n"
        f"    </drake:collision_filter_group>\n"
    )


_HEADER = (
    '<?xml version="1.0"?>\n'
    "<!-- Generated by pipeline/modelgen.py from {src}. Do not edit: edit the parameters. -->\n"
    '<sdf version="1.9" xmlns:drake="http://drake.mit.edu">\n'
    '  <model name="{name}">\n'
)
_FOOTER = "  </model>\n</sdf>\n"

_HAND_COLOR = "0.75 0.75 0.78 1"
_FINGER_COLOR = "0.25 0.3 0.4 1"
_TIP_COLOR = "0.15 0.15 0.15 1"


def hand_sdf(p: HandKinematicsParams, source: str) -> str:
    """Returns the SDF text of a hand of identical finger modules on a box palm."""
    out = [_HEADER.format(src=source, name=p.name)]
    # Palm: boxes plus the wrist adapter; inertia of the boxes lumped at their volume centroid.
    vols = [b.size[0] * b.size[1] * b.size[2] for b in p.palm.boxes]
    com = [sum(v * b.center[k] for v, b in zip(vols, p.palm.boxes, strict=False)) / sum(vols) for k in range(3)]
    ext = [
        max(b.center[k] + b.size[k] / 2 for b in p.palm.boxes) - min(b.center[k] - b.size[k] / 2 for b in p.palm.boxes)
        for k in range(3)
    ]
    out.append('    <link name="palm">\n')
    out.append(_inertial(p.palm.mass, com, _box_inertia(p.palm.mass, ext)))
    for b in p.palm.boxes:
        shape = f"<box><size>{_vec(b.size)}</size></box>"
        out.append(_geometry("box", b.name, [*b.center, 0, 0, 0], shape, _HAND_COLOR))
    if p.palm.adapter_length > 0:
        a = p.palm.adapter_length
        shape = f"<cylinder><radius>{_f(p.palm.adapter_radius)}</radius><length>{_f(a)}</length></cylinder>"
        out.append(_geometry("cyl", "adapter", [0, 0, -a / 2, 0, 0, 0], shape, _HAND_COLOR))
    out.append("    </link>\n")

    f = p.finger
    lim = {k: [math.radians(x) for x in v] for k, v in f.limits_deg.items()}
    lengths, masses, radii = f.lengths, f.masses, f.radii
    for fb in p.fingers:
        n = fb.name
        # Knuckle: J0's child, sharing its origin with J1; a small housing, no collision.
        r0 = radii[0]
        out.append(f'    <link name="{n}_base">\n')
        out.append(f'      <pose relative_to="palm">{_vec([*fb.xyz, *fb.rpy])}</pose>\n')
        out.append(_inertial(f.knuckle_mass, [0, 0, 0], _cylinder_inertia(f.knuckle_mass, r0, 0.01, "z")))
        shape = f"<sphere><radius>{_f(r0)}</radius></sphere>"
        out.append(_geometry("s", f"{n}_knuckle", [0, 0, 0, 0, 0, 0], shape, _FINGER_COLOR, collide=False))
        out.append("    </link>\n")
        # Phalanges: proximal (frame rolled +pi/2 from the base), middle, distal along +x.
        names = [f"{n}_proximal", f"{n}_middle", f"{n}_distal"]
        parents = [f"{n}_base", names[0], names[1]]
        offsets = [[0, 0, 0, math.pi / 2, 0, 0], [lengths[0], 0, 0, 0, 0, 0], [lengths[1], 0, 0, 0, 0, 0]]
        for k in range(3):
            length, m, r = lengths[k], masses[k], radii[k]
            out.append(f'    <link name="{names[k]}">\n')
            out.append(f'      <pose relative_to="{parents[k]}">{_vec(offsets[k])}</pose>\n')
            out.append(_inertial(m, [length / 2, 0, 0], _cylinder_inertia(m, r, length, "x")))
            # The distal capsule ends so that its surface reaches the fingertip reference.
            seg = length if k < 2 else max(length - r, 1e-3)
            pose, shape = _capsule_x(seg, r)
            color = _TIP_COLOR if k == 2 else _FINGER_COLOR
            out.append(_geometry("c", names[k], pose, shape, color))
            out.append("    </link>\n")
        tx, ty = f.tip_offset
        out.append(f'    <frame name="{n}_tip" attached_to="{n}_distal">\n')
        out.append(f'      <pose relative_to="{n}_distal">{_vec([tx, ty, 0, 0, 0, 0])}</pose>\n')
        out.append("    </frame>\n")
        # Joints: J0 abduction, J1 and J2 flexion, J3 flexion coupled 1:1 to J2 (drake:mimic,
        # which Drake turns into a coupler constraint; it has no actuator of its own).
        joints = [
            (f"{n}_j0", "palm", f"{n}_base", lim["j0"], True),
            (f"{n}_j1", f"{n}_base", names[0], lim["j1"], True),
            (f"{n}_j2", names[0], names[1], lim["j2"], True),
            (f"{n}_j3", names[1], names[2], lim["j2"], False),
        ]
        for jname, parent, child, (lo, hi), actuated in joints:
            effort = f.effort_limit if actuated else 0.0
            out.append(f'    <joint name="{jname}" type="revolute">\n')
            out.append(f"      <parent>{parent}</parent>\n      <child>{child}</child>\n")
            out.append("      <axis>\n        <xyz>0 0 1</xyz>\n")
            out.append(
                f"        <limit><lower>{_f(lo)}</lower><upper>{_f(hi)}</upper>"
                f"<effort>{_f(effort)}</effort><velocity>{_f(f.velocity_limit)}</velocity></limit>\n"
            )
            out.append(f"        <dynamics><damping>{_f(f.damping)}</damping></dynamics>\n")
            out.append("      </axis>\n")
            if not actuated:
                out.append(f'      <drake:mimic joint="{n}_j2" multiplier="1" offset="0"/>\n')
            out.append("    </joint>\n")
    # Collisions the real hand cannot make: within a finger, and between the palm and the finger
    # roots (knuckles and proximal phalanges, which sit on the palm's top face).
    for fb in p.fingers:
        n = fb.name
        out.append(_collision_filter(f"{n}_chain", [f"{n}_base", f"{n}_proximal", f"{n}_middle", f"{n}_distal"]))
    roots = ["palm"] + [f"{fb.name}_{s}" for fb in p.fingers for s in ("base", "proximal")]
    out.append(_collision_filter("palm_roots", roots))
    out.append(_FOOTER)
    return "".join(out)


def arm_sdf(p: ArmKinematicsParams, source: str) -> str:
    """Returns the SDF text of a serial arm of capsule links with z / y revolute joints."""
    out = [_HEADER.format(src=source, name=p.name)]
    n = len(p.axes)
    heights = [0.0]  # z of each joint frame (zero configuration: the arm stands straight up)
    for s in p.segments:
        heights.append(heights[-1] + s)
    # Link k (k = 0 the base) spans from its joint to the next joint, the last to the flange.
    spans = [p.segments[0]] + [p.segments[k] if k < n else 0.0 for k in range(1, n)] + [p.flange_offset]
    names = [f"{p.name}_base"] + [f"{p.name}_link{k}" for k in range(1, n + 1)]
    for k, name in enumerate(names):
        z0 = 0.0 if k == 0 else heights[k]
        length, m, r = spans[k], p.masses[k], p.radii[k]
        out.append(f'    <link name="{name}">\n')
        out.append(f'      <pose relative_to="__model__">0 0 {_f(z0)} 0 0 0</pose>\n')
        out.append(_inertial(m, [0, 0, length / 2], _cylinder_inertia(m, r, max(length, r), "z")))
        color = "1 0.5 0.1 1" if k % 2 else "0.85 0.85 0.85 1"
        if length > 1e-6:
            if k == 0 or k == n:
                shape = f"<cylinder><radius>{_f(r)}</radius><length>{_f(length)}</length></cylinder>"
            else:
                shape = f"<capsule><radius>{_f(r)}</radius><length>{_f(length)}</length></capsule>"
            out.append(_geometry("c", name, [0, 0, length / 2, 0, 0, 0], shape, color))
        else:
            shape = f"<sphere><radius>{_f(r)}</radius></sphere>"
            out.append(_geometry("s", name, [0, 0, 0, 0, 0, 0], shape, color))
        out.append("    </link>\n")
    out.append(f'    <frame name="{p.name}_flange" attached_to="{names[-1]}">\n')
    out.append(f'      <pose relative_to="{names[-1]}">0 0 {_f(p.flange_offset)} 0 0 0</pose>\n')
    out.append("    </frame>\n")
    axis_xyz = {"y": "0 1 0", "z": "0 0 1"}
    for k in range(n):
        lim = math.radians(p.limits_deg[k])
        vel = math.radians(p.velocity_limits_deg[k])
        out.append(f'    <joint name="{p.name}_joint{k + 1}" type="revolute">\n')
        out.append(f"      <parent>{names[k]}</parent>\n      <child>{names[k + 1]}</child>\n")
        out.append(f"      <axis>\n        <xyz>{axis_xyz[p.axes[k]]}</xyz>\n")
        out.append(
            f"        <limit><lower>{_f(-lim)}</lower><upper>{_f(lim)}</upper>"
            f"<effort>{_f(p.effort_limits[k])}</effort><velocity>{_f(vel)}</velocity></limit>\n"
        )
        out.append(f"        <dynamics><damping>{_f(p.damping)}</damping></dynamics>\n")
        out.append("      </axis>\n    </joint>\n")
    # The arm's own links do not collide with each other in this model: neighbours overlap at the
    # joints by construction, and the planner keeps the arm clear of everything else instead.
    out.append(_collision_filter(f"{p.name}_links", names))
    out.append(_FOOTER)
    return "".join(out)


def table_sdf() -> str:
    """Returns the SDF text of the work table: a 1.6 x 1.0 x 0.05 m box whose top face is z = 0."""
    shape = "<box><size>1.6 1.0 0.05</size></box>"
    return (
        _HEADER.format(src="pipeline/modelgen.py", name="table")
        + '    <link name="table_top">\n'
        + _inertial(20.0, [0, 0, -0.025], _box_inertia(20.0, [1.6, 1.0, 0.05]))
        + _geometry("b", "table_top", [0, 0, -0.025, 0, 0, 0], shape, "0.55 0.45 0.35 1")
        + "    </link>\n"
        + _FOOTER
    )


def generated_files() -> dict[Path, str]:
    """Returns {path of the SDF file: its text} for every model generated from parameters."""
    files: dict[Path, str] = {}
    for src in sorted((models_dir() / "hands").glob("*.kinematics.yaml")):
        p = yaml_load_typed(schema=HandKinematicsParams, filename=str(src))
        files[sdf_dir() / f"{p.name}.sdf"] = hand_sdf(p, f"models/hands/{src.name}")
    for src in sorted((models_dir() / "arms").glob("*.kinematics.yaml")):
        p = yaml_load_typed(schema=ArmKinematicsParams, filename=str(src))
        files[sdf_dir() / f"{p.name}.sdf"] = arm_sdf(p, f"models/arms/{src.name}")
    files[sdf_dir() / "table.sdf"] = table_sdf()
    return files


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="fail if a committed file is stale")
    args = parser.parse_args(argv)
    stale = []
    for path, text in generated_files().items():
        current = path.read_text() if path.exists() else None
        if current == text:
            continue
        stale.append(path)
        if not args.check:
            tmp = path.with_suffix(".sdf.tmp")
            tmp.write_text(text)
            tmp.replace(path)
            print(f"wrote {path}")
    if args.check and stale:
        print("stale: " + ", ".join(str(s) for s in stale), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
