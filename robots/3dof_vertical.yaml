# A 3-DOF arm in a vertical plane: two motors, one passive joint at the end. Links 2 and 3 are
# balanced (links 2-3 on joint 2, link 3 on joint 3), so the tail feels no gravity; link 1 is not
# balanced, so gravity loads motor 1 through g S_1 cos(th_1) and the nonlinear recursion.
# Link 2's counterweight: (m2 a_G2 + m3 a2) / a_c2 = (0.04 * 0.075 + 0.02 * 0.15) / 0.03 = 0.2 kg.
name: vertical_3dof
description: "A vertical-plane arm with gravity on its proximal link."
plane: vertical
gravity: 9.81
links:
  - { mass: 0.05, inertia: 1.0e-4, length: 0.2, com: 0.1 }
  - mass: 0.04
    inertia: 6.0e-5
    length: 0.15
    com: 0.075
    counterweight: { mass: 0.2, distance: 0.03 }
  - { mass: 0.02, inertia: 4.0e-5, length: 0.1, com: 0.0 }
passive_joints:
  - { joint: 3, stiffness: 0.01, damping: 5.0e-5 }
motion:                # from hanging down to raised, t_f = 0.8 s (for reports)
  from: [-90, 0, 0]
  to: [30, 40, 0]
  time: 0.8
