# Found by the fuzzer: J_1 underflows to 0, so NATURAL_FREQUENCY = inf.
name: found
plane: horizontal
links:
  - { mass: 2.2250738585072014e-308, inertia: 0.0, length: 2.2250738585072014e-308, com: 1e-154 }
  - { mass: 2.2250738585072014e-308, inertia: 2.2250738585072014e-308, length: 2.2250738585072014e-308, com: 0.0 }
passive_joints:
  - { joint: 2, stiffness: 2.2250738585072014e-308, damping: 0.0 }
