flatarm::flat_robot!("./gravity_in_horizontal_plane.yaml");

fn main() {}
