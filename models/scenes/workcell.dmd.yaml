# The fixed scene: the table (top face at z = 0 of the world) and the arm standing on it.
# The hand is welded to the arm from its description's mount; objects are added per run.
directives:
- add_model:
    name: table
    file: package://grasp_transfer_sdf/table.sdf
- add_weld:
    parent: world
    child: table::table_top
- add_model:
    name: kuka_lwr4
    file: package://grasp_transfer_sdf/kuka_lwr4.sdf
- add_weld:
    parent: world
    child: kuka_lwr4::kuka_lwr4_base
    X_PC:
      translation: [-0.5, 0.0, 0.0]
