flatarm::flat_robot!(4);

fn main() {}
