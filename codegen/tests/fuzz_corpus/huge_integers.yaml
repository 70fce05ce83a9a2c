name: huge
plane: horizontal
links:
  - { mass: 18446744073709551616, inertia: 0x10, length: 0o17, com: 1_000 }
  - { mass: 1, inertia: 1, length: 1, com: 0 }
passive_joints:
  - { joint: 18446744073709551616, stiffness: 1, damping: 0 }
  - { joint: -1, stiffness: 1, damping: 0 }
