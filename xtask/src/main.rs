//! `cargo xtask <task>`: reproduction tasks for the chapter's figures.
fn main() {
    eprintln!("usage: cargo xtask <task>");
    std::process::exit(2);
}
