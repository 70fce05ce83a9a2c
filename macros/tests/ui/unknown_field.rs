flatarm::flat_robot!("./unknown_field.yaml");

fn main() {}
