//! Prints the generated, formatted code for one robot file: `cargo run -p flatarm-codegen
//! --example emit -- robots/4dof.yaml`.
fn main() {
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: emit ROBOT.yaml");
        std::process::exit(2);
    };
    match flatarm_codegen::load(std::path::Path::new(&path), &path)
        .and_then(|m| flatarm_codegen::generate_file(&m))
    {
        Ok(text) => print!("{text}"),
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
}
