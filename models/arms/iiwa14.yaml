# Arm description of Drake's KUKA iiwa14 (package drake_models, BSD), its convex-hull collision model.
id: iiwa14
name: KUKA LBR iiwa 14 (7 joints)
model_url: package://drake_models/iiwa_description/sdf/iiwa14_polytope_collision.sdf
base_link: iiwa_link_0
base_pose: {xyz: [-0.55, 0.0, 0.0], rpy_deg: [0.0, 0.0, 0.0]}
joints: [iiwa_joint_1, iiwa_joint_2, iiwa_joint_3, iiwa_joint_4, iiwa_joint_5, iiwa_joint_6, iiwa_joint_7]
# Home, radians: elbow up, the flange pointing down 0.55 m above the table in front of the base (the
# Allegro hand is 0.23 m long: its fingertips clear a 0.2 m bottle).
home: [0.0, 0.2, 0.0, -1.6, 0.0, 1.3, 0.0]
gains: {kp: 2000.0, kd: 100.0}
