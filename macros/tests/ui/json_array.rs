flatarm::flat_robot!("./json_array.yaml");

fn main() {}
