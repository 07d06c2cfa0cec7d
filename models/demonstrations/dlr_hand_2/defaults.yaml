# The default demonstration of each grasp type on this hand (--demo TYPE).
top: top-mug_1
