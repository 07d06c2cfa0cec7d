# The default demonstration of each grasp type on this hand (--demo TYPE).
rim: rim-water_glass
pinch: pinch-coke_bottle
pinch_support: pinch_support-tablet_tube
power: power-dumpling_box
top: top-mug_1
handle: handle-mug_1
