# Benchmark robot: 16 links, 15 motors, 1 passive joint, horizontal plane.
#
# Links 1-14 are the paper's 4-DOF links 1-2 (Tonan et al. 2024, Table III) repeated; links 15-16
# are robots/4dof.yaml's balanced tail (its links 3-4) unchanged, so the tail constants
# (I*_15 = J_15 + J_16, I*_16 = J_16) and the natural frequency (1.417 Hz) are the 4-DOF's.
#
# Balance (docs/physics.md, "Balance (flatness)"), with one passive joint at the end:
# - link 16: centre of mass on joint 16 (com 0, no counterweight), so S_16 = 0;
# - link 15: the counterweight keeps Table III's distance 0.01 m and has the mass that puts the
#   centre of mass of links 15-16 on joint 15:
#   m_c15 = (m_15 a_G15 + D_15 a_15) / a_c15 = (0.028 * 0.071 + 0.0174 * 0.13) / 0.01 = 0.425 kg.
# Links 1-14 need no balancing.
name: bench_16dof
description: "Benchmark arm: fourteen of the paper's proximal links in front of its balanced two-link tail."
plane: horizontal
links:
  - { mass: 2.8e-2, inertia: 3.9e-5, length: 0.13, com: 7.1e-2 }   # link 1
  - { mass: 2.8e-2, inertia: 3.9e-5, length: 0.13, com: 7.1e-2 }   # link 2
  - { mass: 2.8e-2, inertia: 3.9e-5, length: 0.13, com: 7.1e-2 }   # link 3
  - { mass: 2.8e-2, inertia: 3.9e-5, length: 0.13, com: 7.1e-2 }   # link 4
  - { mass: 2.8e-2, inertia: 3.9e-5, length: 0.13, com: 7.1e-2 }   # link 5
  - { mass: 2.8e-2, inertia: 3.9e-5, length: 0.13, com: 7.1e-2 }   # link 6
  - { mass: 2.8e-2, inertia: 3.9e-5, length: 0.13, com: 7.1e-2 }   # link 7
  - { mass: 2.8e-2, inertia: 3.9e-5, length: 0.13, com: 7.1e-2 }   # link 8
  - { mass: 2.8e-2, inertia: 3.9e-5, length: 0.13, com: 7.1e-2 }   # link 9
  - { mass: 2.8e-2, inertia: 3.9e-5, length: 0.13, com: 7.1e-2 }   # link 10
  - { mass: 2.8e-2, inertia: 3.9e-5, length: 0.13, com: 7.1e-2 }   # link 11
  - { mass: 2.8e-2, inertia: 3.9e-5, length: 0.13, com: 7.1e-2 }   # link 12
  - { mass: 2.8e-2, inertia: 3.9e-5, length: 0.13, com: 7.1e-2 }   # link 13
  - { mass: 2.8e-2, inertia: 3.9e-5, length: 0.13, com: 7.1e-2 }   # link 14
  - mass: 2.8e-2                                                   # link 15: last motor
    inertia: 4.5e-5
    length: 0.13
    com: 7.1e-2
    counterweight: { mass: 0.425, distance: 1.0e-2 }
  - { mass: 1.74e-2, inertia: 3.5e-5, length: 0.08, com: 0.0 }     # link 16: passive, balanced
passive_joints:
  - { joint: 16, stiffness: 2.6e-3, damping: 1.87e-5 }
