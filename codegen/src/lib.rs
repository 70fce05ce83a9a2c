//! flatarm-codegen: the generator behind `flat_robot!` (work in progress).
