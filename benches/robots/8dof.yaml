# Benchmark robot: 8 links, 7 motors, 1 passive joint, horizontal plane.
#
# Links 1-6 are the paper's 4-DOF links 1-2 (Tonan et al. 2024, Table III) repeated; links 7-8 are
# robots/4dof.yaml's balanced tail (its links 3-4) unchanged, so the tail constants
# (I*_7 = J_7 + J_8, I*_8 = J_8) and the natural frequency (1.417 Hz) are the 4-DOF's.
#
# Balance (docs/physics.md, "Balance (flatness)"), with one passive joint at the end:
# - link 8: centre of mass on joint 8 (com 0, no counterweight), so S_8 = 0;
# - link 7: the counterweight keeps Table III's distance 0.01 m and has the mass that puts the
#   centre of mass of links 7-8 on joint 7:
#   m_c7 = (m_7 a_G7 + D_7 a_7) / a_c7 = (0.028 * 0.071 + 0.0174 * 0.13) / 0.01 = 0.425 kg.
# Links 1-6 need no balancing.
name: bench_8dof
description: "Benchmark arm: six of the paper's proximal links in front of its balanced two-link tail."
plane: horizontal
links:
  - { mass: 2.8e-2, inertia: 3.9e-5, length: 0.13, com: 7.1e-2 }   # link 1
  - { mass: 2.8e-2, inertia: 3.9e-5, length: 0.13, com: 7.1e-2 }   # link 2
  - { mass: 2.8e-2, inertia: 3.9e-5, length: 0.13, com: 7.1e-2 }   # link 3
  - { mass: 2.8e-2, inertia: 3.9e-5, length: 0.13, com: 7.1e-2 }   # link 4
  - { mass: 2.8e-2, inertia: 3.9e-5, length: 0.13, com: 7.1e-2 }   # link 5
  - { mass: 2.8e-2, inertia: 3.9e-5, length: 0.13, com: 7.1e-2 }   # link 6
  - mass: 2.8e-2                                                   # link 7: last motor
    inertia: 4.5e-5
    length: 0.13
    com: 7.1e-2
    counterweight: { mass: 0.425, distance: 1.0e-2 }
  - { mass: 1.74e-2, inertia: 3.5e-5, length: 0.08, com: 0.0 }     # link 8: passive, balanced
passive_joints:
  - { joint: 8, stiffness: 2.6e-3, damping: 1.87e-5 }
