//! The robots of `robots/`, compiled in through `flat_robot!`: the main job runs their
//! generated code, the code a user reviews in `generated/`. `cli/tests/generated_paths.rs` keeps
//! this list complete and each robot equal to its run-time model.

use flatarm::FlatRobot;

flatarm::flat_robot!("../../robots/2dof.yaml");
flatarm::flat_robot!("../../robots/2dof_coulomb.yaml");
flatarm::flat_robot!("../../robots/2dof_vertical.yaml");
flatarm::flat_robot!("../../robots/3dof_two_springs.yaml");
flatarm::flat_robot!("../../robots/3dof_vertical.yaml");
flatarm::flat_robot!("../../robots/4dof.yaml");

/// Every compiled robot with its file name in `robots/`.
pub const ALL: [(&str, &(dyn FlatRobot + Sync)); 6] = [
    ("2dof.yaml", &Paper2dof),
    ("2dof_coulomb.yaml", &Paper2dofCoulomb),
    ("2dof_vertical.yaml", &Paper2dofVertical),
    ("3dof_two_springs.yaml", &TwoSprings3dof),
    ("3dof_vertical.yaml", &Vertical3dof),
    ("4dof.yaml", &Paper4dof),
];

/// The compiled robot of `robots/<file>`, if this binary has one.
pub fn compiled(file: &str) -> Option<&'static (dyn FlatRobot + Sync)> {
    ALL.iter().find(|(f, _)| *f == file).map(|(_, r)| *r)
}
