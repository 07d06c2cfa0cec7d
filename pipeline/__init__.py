"""Grasp transfer: learn a dexterous grasp from one demonstration and transfer it to novel objects.

An implementation in Drake of Kopicki et al., "Learning dexterous grasps that generalise to novel
objects by combining hand and contact models", ICRA 2014.
"""

__version__ = "0.1.0"
