flatarm::flat_robot!("./paper_table_1_literal.yaml");

fn main() {}
