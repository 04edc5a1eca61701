fn main() {
    eprintln!("benchmark not built yet");
    std::process::exit(1)
}
