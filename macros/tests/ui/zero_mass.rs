flatarm::flat_robot!("./zero_mass.yaml");

fn main() {}
