flatarm::flat_robot!("./paper_table_3_literal.yaml");

fn main() {}
