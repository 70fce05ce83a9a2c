flatarm::flat_robot!("./motor_limit_typo.yaml");

fn main() {}
