//! Starts franka-sim with the FR3 and taskmap's hand, prints its address, and serves until
//! interrupted: `cargo run -p fci --example serve`.

fn main() {
    let dir = std::env::temp_dir().join("taskmap-franka-sim");
    match fci::franka_sim::Server::start(&dir, None) {
        Ok(server) => {
            println!(
                "franka-sim serving the FR3 at {} (log {})",
                server.address(),
                server.log.display()
            );
            loop {
                std::thread::sleep(std::time::Duration::from_secs(3600));
            }
        }
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    }
}
