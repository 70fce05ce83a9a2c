# Found by the fuzzer: J_1 and S_1 overflow to inf, and g S_1 = 0 * inf = NaN in a horizontal plane.
name: found
plane: horizontal
links:
  - { mass: 1e200, inertia: 4.5e-5, length: 1e200, com: 1e200 }
  - { mass: 1.74e-2, inertia: 3.5e-5, length: 0.08, com: 0.0 }
passive_joints:
  - { joint: 2, stiffness: 2.6e-3, damping: 1.87e-5 }
