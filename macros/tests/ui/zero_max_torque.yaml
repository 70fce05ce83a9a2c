name: weak_motors
plane: horizontal
links:
  - { mass: 2.8e-2, inertia: 3.9e-5, length: 0.13, com: 7.1e-2 }
  - mass: 2.8e-2
    inertia: 4.5e-5
    length: 0.13
    com: 7.1e-2
    counterweight: { mass: 0.2, distance: 1.0e-2 }
  - { mass: 1.74e-2, inertia: 3.5e-5, length: 0.08, com: 0.0 }
passive_joints:
  - { joint: 3, stiffness: 2.6e-3, damping: 1.87e-5 }
motors:
  - { max_torque: 1.0, max_speed: 20.0 }
  - { max_torque: 0, max_speed: -3 }
