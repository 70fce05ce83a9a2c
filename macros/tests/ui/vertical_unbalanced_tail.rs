flatarm::flat_robot!("./vertical_unbalanced_tail.yaml");

fn main() {}
