flatarm::flat_robot!("./too_many_links.yaml");

fn main() {}
