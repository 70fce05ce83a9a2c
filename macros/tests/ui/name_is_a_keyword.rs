flatarm::flat_robot!("./name_is_a_keyword.yaml");

fn main() {}
