flatarm::flat_robot!("./infinite_length.yaml");

fn main() {}
