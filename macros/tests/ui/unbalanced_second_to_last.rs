flatarm::flat_robot!("./unbalanced_second_to_last.yaml");

fn main() {}
