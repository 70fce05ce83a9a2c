flatarm::flat_robot!("./zero_length.yaml");

fn main() {}
