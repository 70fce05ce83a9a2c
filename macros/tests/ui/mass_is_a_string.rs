flatarm::flat_robot!("./mass_is_a_string.yaml");

fn main() {}
