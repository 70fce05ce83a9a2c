flatarm::flat_robot!("./passive_joint_duplicated.yaml");

fn main() {}
