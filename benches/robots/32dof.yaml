# Benchmark robot: 32 links, 31 motors, 1 passive joint, horizontal plane.
#
# Links 1-30 are the paper's 4-DOF links 1-2 (Tonan et al. 2024, Table III) repeated, as in
# benches/robots/16dof.yaml; links 31-32 are robots/4dof.yaml's balanced tail (its links 3-4)
# unchanged, so the tail constants and the natural frequency (1.417 Hz) are the 4-DOF's.
#
# Balance (docs/physics.md, "Balance (flatness)"), with one passive joint at the end:
# - link 32: centre of mass on joint 32 (com 0, no counterweight), so S_32 = 0;
# - link 31: the counterweight keeps Table III's distance 0.01 m and has the mass that puts the
#   centre of mass of links 31-32 on joint 31:
#   m_c31 = (m_31 a_G31 + D_31 a_31) / a_c31 = (0.028 * 0.071 + 0.0174 * 0.13) / 0.01 = 0.425 kg.
# Links 1-30 need no balancing.
name: bench_32dof
description: "Benchmark arm: 30 of the paper's proximal links in front of its balanced two-link tail."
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
  - { mass: 2.8e-2, inertia: 3.9e-5, length: 0.13, com: 7.1e-2 }   # link 15
  - { mass: 2.8e-2, inertia: 3.9e-5, length: 0.13, com: 7.1e-2 }   # link 16
  - { mass: 2.8e-2, inertia: 3.9e-5, length: 0.13, com: 7.1e-2 }   # link 17
  - { mass: 2.8e-2, inertia: 3.9e-5, length: 0.13, com: 7.1e-2 }   # link 18
  - { mass: 2.8e-2, inertia: 3.9e-5, length: 0.13, com: 7.1e-2 }   # link 19
  - { mass: 2.8e-2, inertia: 3.9e-5, length: 0.13, com: 7.1e-2 }   # link 20
  - { mass: 2.8e-2, inertia: 3.9e-5, length: 0.13, com: 7.1e-2 }   # link 21
  - { mass: 2.8e-2, inertia: 3.9e-5, length: 0.13, com: 7.1e-2 }   # link 22
  - { mass: 2.8e-2, inertia: 3.9e-5, length: 0.13, com: 7.1e-2 }   # link 23
  - { mass: 2.8e-2, inertia: 3.9e-5, length: 0.13, com: 7.1e-2 }   # link 24
  - { mass: 2.8e-2, inertia: 3.9e-5, length: 0.13, com: 7.1e-2 }   # link 25
  - { mass: 2.8e-2, inertia: 3.9e-5, length: 0.13, com: 7.1e-2 }   # link 26
  - { mass: 2.8e-2, inertia: 3.9e-5, length: 0.13, com: 7.1e-2 }   # link 27
  - { mass: 2.8e-2, inertia: 3.9e-5, length: 0.13, com: 7.1e-2 }   # link 28
  - { mass: 2.8e-2, inertia: 3.9e-5, length: 0.13, com: 7.1e-2 }   # link 29
  - { mass: 2.8e-2, inertia: 3.9e-5, length: 0.13, com: 7.1e-2 }   # link 30
  - mass: 2.8e-2                                                   # link 31: last motor
    inertia: 4.5e-5
    length: 0.13
    com: 7.1e-2
    counterweight: { mass: 0.425, distance: 1.0e-2 }
  - { mass: 1.74e-2, inertia: 3.5e-5, length: 0.08, com: 0.0 }     # link 32: passive, balanced
passive_joints:
  - { joint: 32, stiffness: 2.6e-3, damping: 1.87e-5 }
