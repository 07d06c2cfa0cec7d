"""Objects to grasp: rigid bodies for the physics (SDF) and the meshes the planner's clouds come from."""

import math


def cylinder_sdf(name: str, radius: float, height: float, mass: float) -> str:
    """Returns the SDF text of an upright solid cylinder (body frame at its centre, axis z)."""
    if radius <= 0 or height <= 0 or mass <= 0:
        raise ValueError("cylinder radius, height and mass must be positive")
    ixx = mass * (3 * radius**2 + height**2) / 12
    izz = 0.5 * mass * radius**2
    geometry = f"<cylinder><radius>{radius}</radius><length>{height}</length></cylinder>"
    # Point contact samples a cylinder's rim badly when it rests on a face; a ring of small spheres
    # at both ends gives the table stable support points, as Drake's YCB models do for boxes.
    spheres = "".join(
        f'      <collision name="support_{e}_{k}"><pose>{0.98 * radius * math.cos(a):.6f} '
        f"{0.98 * radius * math.sin(a):.6f} {s * (height / 2 - 1e-3):.6f} 0 0 0</pose>"
        f"<geometry><sphere><radius>1e-3</radius></sphere></geometry></collision>\n"
        for e, s in (("bottom", -1), ("top", 1))
        for k, a in enumerate(2 * math.pi * i / 8 for i in range(8))
    )
    return f"""<?xml version="1.0"?>
<sdf version="1.9">
  <model name="{name}">
    <link name="{name}">
      <inertial>
        <mass>{mass}</mass>
        <inertia><ixx>{ixx}</ixx><ixy>0</ixy><ixz>0</ixz><iyy>{ixx}</iyy><iyz>0</iyz><izz>{izz}</izz></inertia>
      </inertial>
      <visual name="visual"><geometry>{geometry}</geometry>
        <material><diffuse>0.2 0.6 0.3 1</diffuse></material></visual>
      <collision name="collision"><geometry>{geometry}</geometry></collision>
{spheres}    </link>
  </model>
</sdf>
"""
