flatarm::flat_robot!("./name_not_an_identifier.yaml");

fn main() {}
