flatarm::flat_robot!("./unbalanced_last_link.yaml");

fn main() {}
