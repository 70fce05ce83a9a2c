# Found by the fuzzer: g S_1 overflows to inf (G_S_1).
name: found
plane: vertical
gravity: 1.0e308
links:
  - { mass: 10.0, inertia: 0.0, length: 1.0, com: 1.0 }
  - { mass: 1.0, inertia: 1.0, length: 1.0, com: 0.0 }
passive_joints:
  - { joint: 2, stiffness: 2.6e-3, damping: 1.87e-5 }
