name: typo_in_limit
plane: horizontal
links:
  - { mass: 0.0255, inertia: 4.5e-5, length: 0.13, com: 0.071 }
  - { mass: 0.0174, inertia: 3.5e-5, length: 0.08, com: 0.0 }
passive_joints:
  - { joint: 2, stiffness: 2.6e-3, damping: 1.87e-5 }
motors:
  - { max_torq: 0.15 }
