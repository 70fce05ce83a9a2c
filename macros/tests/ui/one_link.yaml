name: one_link
plane: horizontal
links:
  - { mass: 0.0174, inertia: 3.5e-5, length: 0.08, com: 0.0 }
passive_joints:
  - { joint: 1, stiffness: 2.6e-3, damping: 1.87e-5 }
