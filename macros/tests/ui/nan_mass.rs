flatarm::flat_robot!("./nan_mass.yaml");

fn main() {}
