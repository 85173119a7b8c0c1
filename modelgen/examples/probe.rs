fn main() {
    let files = match modelgen::generate(std::path::Path::new("models")) {
        Ok(f) => f,
        Err(d) => { eprint!("{}", modelgen::diag::render(&d)); std::process::exit(1) }
    };
    for (n, t) in files { if n.ends_with(".txt") { println!("=== {n}\n{t}"); } }
}
