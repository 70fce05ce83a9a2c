flatarm::flat_robot!("./unbalanced_middle_passive_link.yaml");

fn main() {}
