flatarm::flat_robot!("./negative_damping.yaml");

fn main() {}
