# The default demonstration of each grasp type on this hand (--demo TYPE).
power: power-coke_bottle
