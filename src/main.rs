fn main() {
    if let Err(e) = sphview::cli::main() {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}
