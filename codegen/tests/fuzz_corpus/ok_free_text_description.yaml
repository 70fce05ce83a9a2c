name: free-text_arm
description: "Unicode é 名前 😀, quotes \" and ', a tab\t, comment markers */ /* // #, braces {} [], ```code```, a backslash \\"
plane: horizontal
balance_tolerance: 1.0e-3
links:
  - { mass: 2.55e-2, inertia: 4.5e-5, length: 0.13, com: 7.1e-2 }
  - { mass: 1.74e-2, inertia: 3.5e-5, length: 0.08, com: 0.0 }
passive_joints:
  - { joint: 2, stiffness: 2.6e-3, damping: 0.0 }
