name: *undefined
plane: &p horizontal
links: &self [ *self ]
passive_joints: [ *p, *p ]
