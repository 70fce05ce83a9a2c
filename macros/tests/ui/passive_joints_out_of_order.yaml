name: backwards
plane: horizontal
links:
  - { mass: 0.05, inertia: 1.0e-4, length: 0.2, com: 0.1 }
  - { mass: 0.04, inertia: 6.0e-5, length: 0.15, com: 0.075, counterweight: { mass: 1.05, distance: 0.03 } }
  - { mass: 0.03, inertia: 5.0e-5, length: 0.12, com: 0.06, counterweight: { mass: 0.14, distance: 0.03 } }
  - { mass: 0.02, inertia: 3.0e-5, length: 0.08, com: 0.0 }
passive_joints:
  - { joint: 4, stiffness: 0.01, damping: 5.0e-5 }
  - { joint: 3, stiffness: 0.01, damping: 5.0e-5 }
