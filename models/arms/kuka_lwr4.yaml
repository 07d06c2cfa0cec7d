# Arm description of the KUKA LWR 4 (schema: pipeline/hand.py, ArmDescription).
id: kuka_lwr4
name: KUKA LWR 4 (7 joints)
model_url: package://grasp_transfer_sdf/kuka_lwr4.sdf
base_link: kuka_lwr4_base
# The base on the table, 0.5 m behind the objects' place at x = 0.
base_pose: {xyz: [-0.5, 0.0, 0.0], rpy_deg: [0.0, 0.0, 0.0]}
joints: [kuka_lwr4_joint1, kuka_lwr4_joint2, kuka_lwr4_joint3, kuka_lwr4_joint4,
         kuka_lwr4_joint5, kuka_lwr4_joint6, kuka_lwr4_joint7]
# A home configuration, radians: elbow up, the flange pointing down in front of the base.
home: [0.0, 0.5, 0.0, -1.4, 0.0, 1.2, 0.0]
# In-plant PD gains of the joint drives (N m / rad, N m s / rad).
gains: {kp: 2000.0, kd: 100.0}
