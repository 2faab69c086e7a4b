//! The `taskmap` binary: the command line and the MCP server of the `taskmap` library.

fn main() -> std::process::ExitCode {
    taskmap::cli::main()
}
