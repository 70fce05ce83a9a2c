# Joint 2 of 3 passive, joint 3 with a motor: the passive joints must be the last ones.
name: passive_elbow
plane: horizontal
links:
  - { mass: 0.028, inertia: 3.9e-5, length: 0.13, com: 0.071 }
  - { mass: 0.028, inertia: 3.9e-5, length: 0.13, com: 0.071, counterweight: { mass: 0.425, distance: 0.01 } }
  - { mass: 0.0174, inertia: 3.5e-5, length: 0.08, com: 0.0 }
passive_joints:
  - { joint: 2, stiffness: 2.6e-3, damping: 1.87e-5 }
