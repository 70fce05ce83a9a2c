# A vertical arm with two motors and three passive joints (p = 3): links 2..5 balanced from the
# tip inward, link 1 loaded by gravity.
name: vertical_p3
plane: vertical
links:
  - { mass: 0.05, inertia: 0.0001, length: 0.2, com: 0.1 }
  - { mass: 0.04, inertia: 6e-05, length: 0.15, com: 0.075, counterweight: { mass: 6.6274999999999995, distance: 0.03 } }
  - { mass: 0.03, inertia: 5e-05, length: 0.12, com: 0.06, counterweight: { mass: 1.0679999999999998, distance: 0.025 } }
  - { mass: 0.025, inertia: 4e-05, length: 0.1, com: 0.05, counterweight: { mass: 0.1625, distance: 0.02 } }
  - { mass: 0.02, inertia: 3e-05, length: 0.08, com: 0.0 }
passive_joints:
  - { joint: 3, stiffness: 0.01, damping: 5.0e-5 }
  - { joint: 4, stiffness: 0.01, damping: 5.0e-5 }
  - { joint: 5, stiffness: 0.01, damping: 5.0e-5 }
