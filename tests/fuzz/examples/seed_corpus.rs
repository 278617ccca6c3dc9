//! Writes the blob target's seeds for this binary's FMU into a folder: a valid FMU state of
//! each stage (`cargo run -p fmu_fuzz --example seed_corpus --no-default-features --features
//! adrc -- tests/fuzz/corpus/fmu_state_blob`).

fn main() {
    let dir = std::path::PathBuf::from(std::env::args().nth(1).expect("usage: seed_corpus <folder>"));
    std::fs::create_dir_all(&dir).expect("the folder");
    let name = <fmu_fuzz::Fuzzed as fmi_export::Model>::MODEL_NAME;
    for (k, seed) in fmu_fuzz::blob::seeds().iter().enumerate() {
        std::fs::write(dir.join(format!("seed-{name}-{k}")), seed).expect("a seed file");
    }
}
