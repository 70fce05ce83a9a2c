flatarm::flat_robot!("./negative_mass.yaml");

fn main() {}
