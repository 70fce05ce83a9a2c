# Tables I and II of Tonan et al. 2024 exactly as printed.
name: paper_2dof_literal
plane: horizontal
links:
  - { mass: 2.55e-2, inertia: 4.5e-5, length: 0.13, com: 7.1e-2, counterweight: { mass: 0.0, distance: 1.0e-2 } }
  - { mass: 8.7e-3, inertia: 3.5e-5, length: 0.08, com: 0.0, counterweight: { mass: 8.7e-3, distance: 0.08 } }
passive_joints:
  - { joint: 2, stiffness: 2.6e-3, damping: 1.87e-5 }
