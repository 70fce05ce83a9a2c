# Found by the fuzzer: the `links:` line forgotten before a blank line. The list folds into the
# plain scalar of `plane`, and the diagnostic quotes it with its line breaks (three lines).
name: found
plane: horizontal

  - { mass: 2.55e-2, inertia: 4.5e-5, length: 0.13, com: 7.1e-2 }
  - { mass: 1.74e-2, inertia: 3.5e-5, length: 0.08, com: 0.0 }
passive_joints:
  - { joint: 2, stiffness: 2.6e-3, damping: 1.87e-5 }
