//! The checked-in corpora replayed through the targets on stable, without libFuzzer: every
//! input that ever found new coverage still passes every check (a regression test of the layer
//! and of the targets' oracles), and the blob seeds restore.

use std::path::Path;

fn replay(target: &str, run: fn(&[u8])) -> usize {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("corpus").join(target);
    let mut inputs: Vec<_> =
        std::fs::read_dir(&dir).expect("the corpus folder").map(|e| e.expect("an entry").path()).collect();
    inputs.sort();
    for input in &inputs {
        let bytes = std::fs::read(input).expect("a corpus file");
        let outcome = std::panic::catch_unwind(|| run(&bytes));
        assert!(outcome.is_ok(), "{} fails its checks", input.display());
    }
    inputs.len()
}

#[test]
fn the_blob_corpus_passes() {
    assert!(replay("fmu_state_blob", fmu_fuzz::blob::run) > 0, "an empty corpus replays nothing");
}

#[test]
fn the_call_sequence_corpus_passes() {
    assert!(replay("call_sequence", fmu_fuzz::calls::run) > 0, "an empty corpus replays nothing");
}

#[test]
fn the_get_set_corpus_passes() {
    assert!(replay("get_set", fmu_fuzz::get_set::run) > 0, "an empty corpus replays nothing");
}

/// The seeds are what the blob target's checks start from: valid states that restore, in each
/// stage.
#[test]
fn the_blob_seeds_restore() {
    for seed in fmu_fuzz::blob::seeds() {
        fmu_fuzz::blob::run(&seed);
        let (options, blob) = seed.split_first().expect("a seed");
        assert_eq!(options & 12, 0, "seeds need no fix-up");
        assert_eq!(&blob[..8], b"FMI2SLVS");
    }
}
