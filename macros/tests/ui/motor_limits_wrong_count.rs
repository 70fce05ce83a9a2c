flatarm::flat_robot!("./motor_limits_wrong_count.yaml");

fn main() {}
