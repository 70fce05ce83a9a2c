# The paper's 2-DOF arm (robots/2dof.yaml) turned into a vertical plane. Link 2 stays balanced, so
# the passive joint feels no gravity; link 1 need not be balanced, and its static moment loads the
# motor with g S_1 cos(th_1) (docs/physics.md, "Balance (flatness)"), added by the generated laws.
name: paper_2dof_vertical
description: "The 2-DOF prototype of Tonan et al. 2024 in a vertical plane."
plane: vertical
gravity: 9.81
links:
  - { mass: 2.55e-2, inertia: 4.5e-5, length: 0.13, com: 7.1e-2 }
  - { mass: 1.74e-2, inertia: 3.5e-5, length: 0.08, com: 0.0 }
passive_joints:
  - { joint: 2, stiffness: 2.6e-3, damping: 1.87e-5 }
# The reference motion stays below the horizontal: held open loop, an arm stopped above its
# joint sits at an unstable equilibrium and falls at the first error (tests/properties.rs).
motion:                # a swing of 120 deg below the horizontal in 0.8 s (for reports)
  from: [-150, 0]
  to: [-30, 0]
  time: 0.8
