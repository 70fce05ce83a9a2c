# Table III of Tonan et al. 2024 exactly as printed: link 4 has a_G = 0 and an 8.7 g
# counterweight at 0.08 m, link 3 a 0.38 kg counterweight at 0.01 m. Neither assembly is balanced.
name: paper_4dof_literal
plane: horizontal
links:
  - { mass: 2.8e-2, inertia: 3.9e-5, length: 1.3e-1, com: 7.1e-2, counterweight: { mass: 0.0, distance: 1.0e-2 } }
  - { mass: 2.8e-2, inertia: 3.9e-5, length: 1.3e-1, com: 7.1e-2, counterweight: { mass: 0.0, distance: 1.0e-2 } }
  - { mass: 2.8e-2, inertia: 4.5e-5, length: 1.3e-1, com: 7.1e-2, counterweight: { mass: 3.8e-1, distance: 1.0e-2 } }
  - { mass: 8.7e-3, inertia: 3.5e-5, length: 0.8e-1, com: 0.0, counterweight: { mass: 8.7e-3, distance: 0.8e-1 } }
passive_joints:
  - { joint: 4, stiffness: 2.6e-3, damping: 1.87e-5 }
