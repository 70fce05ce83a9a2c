# The paper's 2-DOF (robots/2dof.yaml) with dry friction at its passive joint: a kinetic Coulomb
# torque F = 2e-4 N m, about the viscous torque c qd at the 0.6 s motion's passive speed.
# Static friction equals the kinetic level (no `stiction` given, so F_s = F). `flatarm check`
# prints the stick band F/k = +-4.4 deg, where a joint that stops stays; the laws `coulomb` (exact
# compensation) and `equivalent-viscous` (the paper's equivalent damper) are for this joint
# (docs/friction.md).
name: paper_2dof_coulomb
description: "The paper's 2-DOF with Coulomb friction F = 2e-4 N m at its passive joint."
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
    coulomb: 2.0e-4    # N m: kinetic Coulomb friction F (stick band F/k = 0.077 rad)
    max_deflection: 90 # deg: the spring's range
motors:
  - { max_torque: 0.15, max_speed: 30.0 }
motion:                # 0 -> 180 deg in 1.0 s (an independent prototype's; 0.6 s is the paper's)
  from: [0, 0]
  to: [180, 0]
  time: 1.0
