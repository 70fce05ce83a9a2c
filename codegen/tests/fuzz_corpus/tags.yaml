--- !Robot
name: !!str tagged
plane: !<tag:yaml.org,2002:str> horizontal
links:
  - { mass: !!float 2.55e-2, inertia: !!binary AAAA, length: !!int 1, com: !Custom 7.1e-2 }
  - !!map { mass: 1.74e-2, inertia: 3.5e-5, length: 0.08, com: !!null }
passive_joints: !!seq
  - { joint: !!str 2, stiffness: 2.6e-3, damping: 1.87e-5 }
