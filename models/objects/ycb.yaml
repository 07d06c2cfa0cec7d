# Drake's YCB objects (package drake_models, BSD / CC-BY-4.0 meshes) used as extra novel objects.
# Drake collides some of them as boxes; the project decomposes their visual meshes instead.
objects:
  - package://drake_models/ycb/003_cracker_box.sdf
  - package://drake_models/ycb/004_sugar_box.sdf
  - package://drake_models/ycb/005_tomato_soup_can.sdf
  - package://drake_models/ycb/006_mustard_bottle.sdf
  - package://drake_models/ycb/009_gelatin_box.sdf
  - package://drake_models/ycb/010_potted_meat_can.sdf
