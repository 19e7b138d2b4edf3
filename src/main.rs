fn main() {
    std::process::exit(fpalab::cli::main());
}
