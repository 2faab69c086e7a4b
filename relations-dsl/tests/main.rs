//! The crate's integration tests as one binary: each file beside this one is a module, so
//! they are linked once, not once a file, and run side by side. A file with a process-wide
//! setting of its own (a counting allocator) stays a binary of its own (`Cargo.toml`).

mod conventions;
mod pipeline;
