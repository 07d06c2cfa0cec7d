# KUKA LWR 4: the numbers from which pipeline/modelgen.py writes sdf/kuka_lwr4.sdf.
# Source: shared/reference/robots.md. Metres, kilograms; limits in degrees where marked.
name: kuka_lwr4
# Height of each joint above the previous one along the arm (J1 sits on top of the base).
segments: [0.11, 0.2005, 0.2, 0.2, 0.2, 0.19, 0.0]
# Distance from J7 to the flange face.
flange_offset: 0.078
axes: [z, y, z, y, z, y, z]
limits_deg: [170, 120, 170, 120, 170, 120, 170]
velocity_limits_deg: [110, 110, 128, 128, 204, 184, 184]
effort_limits: [176, 176, 100, 100, 100, 38, 38]
# Link masses (base, link1..link7) and capsule radii; about 16 kg in all as the real arm.
masses: [4.0, 2.7, 2.7, 2.5, 2.5, 1.7, 1.6, 0.3]
radii: [0.07, 0.065, 0.065, 0.06, 0.06, 0.055, 0.05, 0.04]
damping: 0.5
