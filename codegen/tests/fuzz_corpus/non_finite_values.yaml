name: non_finite
plane: vertical
gravity: .inf
balance_tolerance: .nan
links:
  - { mass: .nan, inertia: .inf, length: -.inf, com: 1e400 }
  - { mass: .NaN, inertia: -.Inf, length: 1e-400, com: -1e400, counterweight: { mass: .nan, distance: .inf } }
passive_joints:
  - { joint: 2, stiffness: .inf, damping: .nan }
