# A 3-DOF arm with one motor and two passive joints (p = 2): links 2 and 3 are balanced (link 3
# centred on joint 3, links 2-3 on joint 2 through link 2's counterweight), so the tail of links
# 1-3 is linear; link 1 turns about the base and need not be balanced.
# Link 2's counterweight: (m2 a_G2 + m3 a2) / a_c2 = (0.02 * 0.05 + 0.01 * 0.1) / 0.02 = 0.1 kg.
name: two_springs_3dof
description: "A horizontal arm with two passive joints, each with a spring and a damper."
plane: horizontal
links:
  - { mass: 0.03, inertia: 4.0e-5, length: 0.12, com: 0.06 }
  - mass: 0.02
    inertia: 3.0e-5
    length: 0.1
    com: 0.05
    counterweight: { mass: 0.1, distance: 0.02 }
  - { mass: 0.01, inertia: 2.0e-5, length: 0.08, com: 0.0 }
passive_joints:
  - { joint: 2, stiffness: 1.0e-2, damping: 3.0e-5 }
  - { joint: 3, stiffness: 3.0e-3, damping: 1.0e-5 }
# Robust laws emitted as straight-line code (R = 3 would need degree 4pR + 5 = 29).
robust_orders: [2]
motion:                # a quarter turn in 1 s (for reports)
  from: [0, 0, 0]
  to: [90, 0, 0]
  time: 1.0
