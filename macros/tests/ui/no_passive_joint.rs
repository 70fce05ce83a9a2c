flatarm::flat_robot!("./no_passive_joint.yaml");

fn main() {}
