flatarm::flat_robot!("./zero_max_torque.yaml");

fn main() {}
