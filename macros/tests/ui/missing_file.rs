flatarm::flat_robot!("./no_such_robot.yaml");

fn main() {}
