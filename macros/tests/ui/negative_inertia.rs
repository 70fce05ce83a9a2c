flatarm::flat_robot!("./negative_inertia.yaml");

fn main() {}
