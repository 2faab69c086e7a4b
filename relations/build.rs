//! Rebuilds the crate when a `.rel` file is added to or removed from `forms/`: the folder
//! macro reads every file through `include_str!`, which only watches files that exist.

fn main() {
    println!("cargo:rerun-if-changed=forms");
}
