flatarm::flat_robot!("./not_yaml.yaml");

fn main() {}
