# Two passive joints (p = 2): links 2, 3 and 4 must all be balanced. Links 4 and 2 are; link 3,
# the middle passive link, has no counterweight, so links 3-4 are 84 mm ahead of joint 3.
name: bad_middle
plane: horizontal
links:
  - { mass: 0.05, inertia: 1.0e-4, length: 0.2, com: 0.1 }
  - { mass: 0.04, inertia: 6.0e-5, length: 0.15, com: 0.075, counterweight: { mass: 0.35, distance: 0.03 } }
  - { mass: 0.03, inertia: 5.0e-5, length: 0.12, com: 0.06 }
  - { mass: 0.02, inertia: 3.0e-5, length: 0.08, com: 0.0 }
passive_joints:
  - { joint: 3, stiffness: 0.01, damping: 5.0e-5 }
  - { joint: 4, stiffness: 0.01, damping: 5.0e-5 }
