//! The `taskmap` binary.

fn main() -> std::process::ExitCode {
    sim::cli::main()
}
