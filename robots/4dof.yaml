# The simulated 4-DOF robot of Tonan et al. (Robotica 2024), section 5 and Table III, as a
# balanced design.
#
# Link 4 is the balanced assembly of the 2-DOF's link 2 (8.7 g + 8.7 g, centre of mass on joint 4,
# I_G 3.5e-5). Table III's 0.38 kg counterweight on link 3 leaves the centre of mass of links 3-4
# 1.06 mm ahead of joint 3; the paper's appendix eliminates the counterweights through the balance
# conditions, so here link 3's counterweight keeps Table III's distance (0.01 m) and has the mass
# that balances links 3-4 on joint 3: (m3 a_G3 + (m4 + m_c4) a3) / a_c3
# = (0.028 * 0.071 + 0.0174 * 0.13) / 0.01 = 0.425 kg.
# The literal table is tests/ui/paper_table_3_literal.yaml, which must fail to build.
name: paper_4dof
description: "Tonan et al. 2024, section 5: three motors, one passive joint."
plane: horizontal
links:
  - { mass: 2.8e-2, inertia: 3.9e-5, length: 0.13, com: 7.1e-2 }
  - { mass: 2.8e-2, inertia: 3.9e-5, length: 0.13, com: 7.1e-2 }
  - mass: 2.8e-2
    inertia: 4.5e-5
    length: 0.13
    com: 7.1e-2
    counterweight: { mass: 0.425, distance: 1.0e-2 }
  - { mass: 1.74e-2, inertia: 3.5e-5, length: 0.08, com: 0.0 }
passive_joints:
  # max_deflection: the spring's range, deg. The paper's own 0.5 s motion deflects it 182 deg,
  # which no torsion spring of this size allows: the reports run that motion at the shortest
  # time within this range instead.
  - { joint: 4, stiffness: 2.6e-3, damping: 1.87e-5, max_deflection: 120 }
# Motor limits (N m, rad/s of each joint), from gearmotors sized for the section-5 motion, whose
# exact-law peaks are 3.2, 1.7 and 0.43 N m, and 14, 13 and 50 rad/s (joint 3 turns back and
# forth to keep the last link on its degree-11 path while joints 1 and 2 follow quintics).
motors:
  - { max_torque: 5.0, max_speed: 30.0 }
  - { max_torque: 2.5, max_speed: 30.0 }
  - { max_torque: 0.8, max_speed: 60.0 }
# Robust laws in both actuation modes, as straight-line code (docs/physics.md, "Robustness orders").
robust_orders: [2, 3]
motion:                # section 5: t_f = 0.5 s (for reports)
  from: [-20, -20, -20, 0]
  to: [185, 35, 20, 0]
  time: 0.5
# How well the spring and the damper are known (relative half-widths), and what "settled" means:
# `flatarm plan ... --time best` chooses the law and the fastest motion that settles within
# 0.1 deg for every k and c in these bands, within the motor limits and the spring's range.
uncertainty: { stiffness: 0.10, damping: 0.30 }
settle: { residual: 0.1 }
