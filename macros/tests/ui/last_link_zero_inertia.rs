flatarm::flat_robot!("./last_link_zero_inertia.yaml");

fn main() {}
