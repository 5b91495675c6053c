//! Prints a PDDL file in canonical form: `cargo run -p apf-pddl --example print -- FILE`.

fn main() {
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: print FILE.pddl");
        std::process::exit(2);
    };
    let text = match std::fs::read_to_string(&path) {
        Ok(text) => text,
        Err(error) => {
            eprintln!("{path}: {error}");
            std::process::exit(31);
        }
    };
    let source = apf_pddl::SourceFile::new(path, text);
    match apf_pddl::parse(&source.text) {
        Ok(file) => print!("{}", apf_pddl::print_file(&file)),
        Err(error) => {
            eprintln!("{}", error.one_line(&source));
            std::process::exit(31);
        }
    }
}
