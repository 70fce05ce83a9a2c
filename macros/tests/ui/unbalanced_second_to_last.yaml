name: bad_elbow
plane: horizontal
links:
  - { mass: 0.028, inertia: 3.9e-5, length: 0.13, com: 0.071 }
  - { mass: 0.028, inertia: 3.9e-5, length: 0.13, com: 0.071, counterweight: { mass: 0.3, distance: 0.01 } }
  - { mass: 0.0174, inertia: 3.5e-5, length: 0.08, com: 0.0 }
passive_joints:
  - { joint: 3, stiffness: 2.6e-3, damping: 1.87e-5 }
