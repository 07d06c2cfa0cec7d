# The fixed scene: the table, its top face at z = 0 of the world. The arm is welded to the world at
# its description's base_pose and the hand to the arm at its description's mount; objects are added
# per run.
directives:
- add_model:
    name: table
    file: package://grasp_transfer_sdf/table.sdf
- add_weld:
    parent: world
    child: table::table_top
