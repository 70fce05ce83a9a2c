{"name": "json_arm", "plane": "vertical", "gravity": 9.81,
 "links": [{"mass": 0.05, "inertia": 1.0e-4, "length": 0.2, "com": 0.1},
           {"mass": 0.04, "inertia": 6.0e-5, "length": 0.15, "com": 0.075, "counterweight": {"mass": 0.2, "distance": 0.03}},
           {"mass": 0.02, "inertia": 4.0e-5, "length": 0.1, "com": 0.0}],
 "passive_joints": [{"joint": 3, "stiffness": 0.01, "damping": 5.0e-5}]}
