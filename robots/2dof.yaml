# The 2-DOF prototype of Tonan et al. (Robotica 2024), Tables I and II, as a balanced design.
#
# Table I gives link 2 a mass of 8.7 g, a_G = 0 and a counterweight of 8.7 g at 0.08 m, which
# would put link 2's centre of mass 40 mm behind its joint. The paper's formulas and its measured
# 1.4 Hz treat link 2 as balanced, so link 2 here is the balanced assembly: mass 8.7 g + 8.7 g,
# centre of mass on joint 2, barycentric inertia 3.5e-5 kg m^2 (I*_2 = 3.5e-5). Link 1 need not be
# balanced (its static moment never enters the dynamics in a horizontal plane).
# The literal table is tests/ui/paper_table_1_literal.yaml, which must fail to build.
name: paper_2dof
description: "Tonan et al. 2024, section 4: one motor, one passive joint with a spring and viscous friction."
plane: horizontal
links:
  - mass: 2.55e-2      # kg
    inertia: 4.5e-5    # kg m^2, about the link's centre of mass
    length: 0.13       # m, joint 1 to joint 2
    com: 7.1e-2        # m, centre of mass from joint 1
  - mass: 1.74e-2      # kg: 8.7 g link + 8.7 g counterweight
    inertia: 3.5e-5
    length: 0.08
    com: 0.0           # balanced: centre of mass on joint 2
passive_joints:
  - joint: 2
    stiffness: 2.6e-3  # N m/rad (Table II)
    damping: 1.87e-5   # N m s/rad (Table II)
    max_deflection: 90 # deg: the spring's range (the paper's 0.6 s motion deflects it 76 deg)
# The motor's limits (N m, rad/s of joint 1), from a small gearmotor that fits this arm: the
# paper's 0.6 s motion peaks at 0.098 N m and 15 rad/s under the exact law. `flatarm plan ...
# --time min` finds the shortest motion within them.
motors:
  - { max_torque: 0.15, max_speed: 30.0 }
# Robust laws in both actuation modes, as straight-line code (docs/physics.md, "Robustness orders").
robust_orders: [2, 3]
motion:                # Table II: q1 0 -> 180 deg, q2 0 -> 0, t_f = 0.6 s (for reports)
  from: [0, 0]
  to: [180, 0]
  time: 0.6
# How well the spring and the damper are known (relative half-widths), and what "settled" means:
# `flatarm plan ... --time best` chooses the law and the fastest motion that settles within
# 0.1 deg for every k and c in these bands, within the motor limits and the spring's range.
uncertainty: { stiffness: 0.10, damping: 0.30 }
settle: { residual: 0.1 }
