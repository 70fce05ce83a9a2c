name: [not, a, string]
description: { a: map }
plane: 3
gravity: "9.81"
links: { mass: 0.1 }
passive_joints: "2"
