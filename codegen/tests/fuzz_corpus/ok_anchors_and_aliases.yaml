# Anchors and aliases used as intended: the name repeats the description, the links share a
# counterweight and the passive joint's numbers are aliased.
description: &n aliased_arm
name: *n
plane: horizontal
links:
  - { mass: 2.55e-2, inertia: 4.5e-5, length: 0.13, com: 7.1e-2, counterweight: &cw { mass: 0.0, distance: 0.01 } }
  - { mass: 1.74e-2, inertia: &i 3.5e-5, length: 0.08, com: 0.0, counterweight: *cw }
passive_joints:
  - { joint: 2, stiffness: &k 2.6e-3, damping: 1.87e-5 }
