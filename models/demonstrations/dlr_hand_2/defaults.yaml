# The default demonstration of each grasp type on this hand (--demo TYPE).
top: top-mug_1
pinch_support: pinch_support-coke_bottle
handle: handle-mug_1
