# The last link has no inertia about its joint: I_G = 0, centre of mass on the joint, no
# counterweight. It is balanced, but its passive joint has no dynamics.
name: weightless_tip
plane: horizontal
links:
  - { mass: 0.0255, inertia: 4.5e-5, length: 0.13, com: 0.071 }
  - { mass: 0.0174, inertia: 0.0, length: 0.08, com: 0.0 }
passive_joints:
  - { joint: 2, stiffness: 2.6e-3, damping: 1.87e-5 }
