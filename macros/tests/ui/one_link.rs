flatarm::flat_robot!("./one_link.yaml");

fn main() {}
