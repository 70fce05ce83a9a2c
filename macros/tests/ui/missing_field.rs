flatarm::flat_robot!("./missing_field.yaml");

fn main() {}
