flatarm::flat_robot!("./unbalanced_both_tail_links.yaml");

fn main() {}
