flatarm::flat_robot!("./empty_file.yaml");

fn main() {}
