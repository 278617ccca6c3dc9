//! `cargo xtask <command>`: project automation (see README).
fn main() {
    eprintln!("usage: cargo xtask package");
    std::process::exit(2);
}
