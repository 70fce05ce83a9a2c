flatarm::flat_robot!("./passive_joints_out_of_order.yaml");

fn main() {}
