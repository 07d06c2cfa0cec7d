# The bundled stand-ins for the objects the paper names (sizes from
# shared/reference/evaluation-protocol.md). `python -m pipeline.objects` builds each shape in code
# (trimesh, manifold3d), decomposes it into convex parts (CoACD) and writes
# models/objects/<id>/ (mesh, parts, SDF, meta.json); the results are committed.
# Metres, kg/m^3. Shapes and their parameters: pipeline/objects.py (SHAPES).
# rest: "upright" rests on the face the shape was built on (z = 0); "stable" takes the most
# probable stable pose of the mesh.
objects:
  - {id: mug_1, name: "mug 1 (round handle)", shape: cup, density: 2300, rest: upright,
     dims: {r_bottom: 0.040, r_top: 0.041, height: 0.098, wall: 0.004, base: 0.007,
            handle: 1, handle_span: 0.060, handle_reach: 0.032, handle_thickness: 0.010}}
  - {id: mug_2, name: "mug 2 (square handle)", shape: cup, density: 2300, rest: upright,
     dims: {r_bottom: 0.0425, r_top: 0.0425, height: 0.095, wall: 0.004, base: 0.007,
            handle: 2, handle_span: 0.064, handle_reach: 0.030, handle_thickness: 0.011}}
  - {id: mug_3, name: "mug 3 (small, tapered, thin handle)", shape: cup, density: 2300, rest: upright,
     dims: {r_bottom: 0.034, r_top: 0.0375, height: 0.090, wall: 0.0035, base: 0.006,
            handle: 1, handle_span: 0.050, handle_reach: 0.026, handle_thickness: 0.008}}
  - {id: water_glass, name: "water glass", shape: cup, density: 2500, rest: upright,
     dims: {r_bottom: 0.030, r_top: 0.035, height: 0.110, wall: 0.0025, base: 0.008, handle: 0}}
  - {id: tea_cup_1, name: "tea cup 1", shape: cup, density: 2300, rest: upright,
     dims: {r_bottom: 0.030, r_top: 0.0425, height: 0.065, wall: 0.003, base: 0.006,
            handle: 1, handle_span: 0.035, handle_reach: 0.022, handle_thickness: 0.007}}
  - {id: tea_cup_2, name: "tea cup 2", shape: cup, density: 2300, rest: upright,
     dims: {r_bottom: 0.035, r_top: 0.045, height: 0.060, wall: 0.003, base: 0.006,
            handle: 2, handle_span: 0.032, handle_reach: 0.020, handle_thickness: 0.007}}
  - {id: coke_bottle, name: "coke bottle", shape: bottle, density: 600, rest: upright,
     dims: {radius: 0.0325, height: 0.200, shoulder: 0.125, neck_radius: 0.013, cap_height: 0.018}}
  - {id: tablet_tube, name: "tablet tube", shape: cylinder, density: 700, rest: upright,
     dims: {radius: 0.015, height: 0.100, cap_radius: 0.0165, cap_height: 0.015}}
  - {id: toothpaste_tube, name: "toothpaste tube", shape: tube, density: 900, rest: stable,
     dims: {length: 0.190, width: 0.045, thickness: 0.030, seal: 0.004, cap_radius: 0.013, cap_length: 0.018}}
  - {id: dumpling_box, name: "instant dumplings box", shape: box, density: 260, rest: stable,
     dims: {x: 0.150, y: 0.100, z: 0.050}}
  - {id: chocsticks_box, name: "chocolate sticks box", shape: box, density: 300, rest: stable,
     dims: {x: 0.200, y: 0.060, z: 0.040}}
  - {id: drops_box, name: "orange-drops box", shape: box, density: 900, rest: stable,
     dims: {x: 0.060, y: 0.045, z: 0.020}}
  - {id: herring_tin, name: "herring tin", shape: stadium, density: 800, rest: stable,
     dims: {length: 0.160, width: 0.100, height: 0.030}}
  - {id: spray_tin, name: "lubricant spray tin", shape: bottle, density: 450, rest: upright,
     dims: {radius: 0.0325, height: 0.200, shoulder: 0.165, neck_radius: 0.012, cap_height: 0.012}}
  - {id: moisturiser, name: "moisturiser bottle", shape: cylinder, density: 800, rest: upright,
     dims: {radius: 0.0275, height: 0.150, cap_radius: 0.020, cap_height: 0.025}}
  - {id: antiperspirant, name: "anti-perspirant", shape: cylinder, density: 700, rest: upright,
     dims: {radius: 0.0225, height: 0.150, cap_radius: 0.0225, cap_height: 0.035}}
  - {id: stapler, name: "stapler", shape: stapler, density: 1300, rest: upright,
     dims: {length: 0.150, width: 0.040, height: 0.060}}
  - {id: wooden_bowl, name: "wooden bowl", shape: bowl, density: 700, rest: upright,
     dims: {radius: 0.075, height: 0.060, wall: 0.006, base_radius: 0.040}}
  - {id: cutlery_holder, name: "cutlery holder", shape: open_box, density: 600, rest: upright,
     dims: {x: 0.120, y: 0.090, z: 0.110, wall: 0.004}}
