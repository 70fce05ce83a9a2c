flatarm::flat_robot!("./every_joint_passive.yaml");

fn main() {}
