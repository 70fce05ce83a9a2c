flatarm::flat_robot!("./passive_joint_not_at_end.yaml");

fn main() {}
