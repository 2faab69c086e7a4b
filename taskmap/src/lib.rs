//! The `taskmap` command line and MCP server.
//!
//! In the map (`ARCHITECTURE.md`) this is the top: it parses arguments, calls the library
//! crates (`runtime` to validate, `sim` to run, `experiments` for the paper's tables,
//! `planner` for the language model) and prints. One module per command group in [`cli`];
//! `mcp` serves the same functions as MCP tools over stdio. The binary is [`cli::main`]; it
//! is a library too so that tests can check a command line parses ([`cli::accepts`]).

// clap makes the arguments' doc comments the `--help` text, and JSON examples there
// (`{"point":[0,0,0]}`) are for the terminal, not intra-doc links.
#![allow(rustdoc::broken_intra_doc_links)]

pub mod cli;
mod mcp;
mod table;
