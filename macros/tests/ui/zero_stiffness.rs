flatarm::flat_robot!("./zero_stiffness.yaml");

fn main() {}
