# robots/3dof_vertical.yaml with the last link's centre of mass 10 mm off its joint: in a vertical
# plane gravity would then act on the passive joint.
name: vertical_bad_tip
plane: vertical
gravity: 9.81
links:
  - { mass: 0.05, inertia: 1.0e-4, length: 0.2, com: 0.1 }
  - { mass: 0.04, inertia: 6.0e-5, length: 0.15, com: 0.075, counterweight: { mass: 0.2, distance: 0.03 } }
  - { mass: 0.02, inertia: 4.0e-5, length: 0.1, com: 0.01 }
passive_joints:
  - { joint: 3, stiffness: 0.01, damping: 5.0e-5 }
