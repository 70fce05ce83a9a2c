name: first
plane: horizontal
links: []
passive_joints: []
---
name: second
plane: horizontal
...
