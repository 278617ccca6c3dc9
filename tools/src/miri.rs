//! `cargo xtask miri`: the tests that call the exported C functions from Rust, under Miri (the
//! nightly toolchain's interpreter, which reports undefined behaviour: out-of-bounds and
//! use-after-free accesses, aliasing violations under Stacked Borrows, calls through a function
//! pointer of the wrong type, pointers made from integers). Installs the nightly toolchain with
//! Miri if it is missing. About 13 minutes here; `cargo xtask test` runs the layer's C ABI tests
//! of it ([`check_abi`]) and the boundary tests of one FMU per face ([`check_boundary`]) in its
//! soundness lane.
//!
//! What runs: the layer's unit tests (the state blob's format and store, the instance, the
//! calling-sequence table), `fmu/export/tests/abi.rs` (every exported FMI 2.0 function, in
//! process, on a toy slave) and `abi_fmi3_types.rs` (FMI 3.0's types through their C functions), and each FMU crate's own boundary tests (threads, many instances,
//! instantiate/free cycles, long runs, rejected calls; fewer instances and steps under Miri,
//! see `ffi::testing::checks`) and the plant's sensor and rate tests through its C boundary.
//! What cannot run under Miri: anything that loads a binary or runs C (`fmu/host`, the C hosts,
//! the Python importers, `tests/rust_fmi`): Miri interprets Rust only.
//!
//! Flags: `-Zmiri-strict-provenance` (no pointer is made from an integer: the FMU-state handles
//! are numbers the layer looks up, given out as pointers without provenance) and
//! `-Zmiri-deterministic-floats` (Miri otherwise perturbs the last bits of `powf` and the like,
//! which the tests that compare traces bit for bit would report).

use crate::{DynError, ensure_nightly, fmus, nightly_cargo, run};

const MIRIFLAGS: &str = "-Zmiri-strict-provenance -Zmiri-deterministic-floats";

/// The test runs, as `cargo miri test` arguments: the layer's, then each FMU crate's
/// `boundary-tests` ([`fmus`]).
fn runs() -> Result<Vec<Vec<String>>, DynError> {
    let layer =
        [vec!["-p", "fmi_export", "--lib"], vec!["-p", "fmi_export", "--test", "abi", "--test", "abi_fmi3_types"]];
    let mut runs: Vec<Vec<String>> = layer.iter().map(|r| r.iter().map(|a| a.to_string()).collect()).collect();
    for fmu in fmus::all()?.iter().filter(|f| !f.boundary_tests.is_empty()) {
        let mut run = vec!["-p".to_owned(), fmu.package.clone()];
        run.extend(fmu.boundary_tests.iter().flat_map(|t| ["--test".to_owned(), t.clone()]));
        runs.push(run);
    }
    Ok(runs)
}

/// `cargo xtask miri`: every run.
pub fn check() -> Result<(), DynError> {
    check_runs(runs()?)
}

/// The layer's C ABI tests alone, for `cargo xtask test`'s soundness lane: `abi.rs` (every
/// exported FMI 2.0 function on a toy slave) and `abi_fmi3_types.rs` (FMI 3.0's types through
/// their C functions), where the layer's `unsafe` is. The other FMU crates' boundary tests (all
/// but [`LANE_FMUS`], see [`check_boundary`]), the layer's unit tests and the plant's sensor and
/// rate tests stay with `cargo xtask miri` (with every FMU's boundary tests in the lane the
/// suite took 28 min of its 25).
pub fn check_abi() -> Result<(), DynError> {
    let layer = runs()?.into_iter().filter(|run| run.get(1).is_some_and(|p| p == "fmi_export"));
    check_runs(layer.filter(|run| run.iter().any(|a| a == "--test")).collect())
}

/// The boundary tests of [`LANE_FMUS`], for `cargo xtask test`'s soundness lane. Every FMU
/// crate's boundary tests are the layer's generic ones (`boundary_checks!`, `scale_check!`)
/// on its model: the layer's `unsafe` is the same code under each, so one model per face covers
/// it; the others run in `cargo xtask miri`.
pub fn check_boundary() -> Result<(), DynError> {
    let chosen = runs()?.into_iter().filter(|run| run.get(1).is_some_and(|p| LANE_FMUS.contains(&p.as_str())));
    check_runs(chosen.collect())
}

/// The FMU crates whose boundary tests run under Miri in `cargo xtask test`: the PID controller
/// (FMI 2.0 and 3.0, the fastest of ours under Miri: 80 s) and StateSpace (the FMI 3.0-only
/// example, with arrays and structural parameters).
const LANE_FMUS: [&str; 2] = ["pid_controller", "state_space"];

fn check_runs(runs: Vec<Vec<String>>) -> Result<(), DynError> {
    ensure_nightly(&["miri", "rust-src"])?;
    run(nightly_cargo().args(["miri", "setup"]))?;
    for args in &runs {
        let started = std::time::Instant::now();
        run(nightly_cargo().args(["miri", "test", "--quiet"]).args(args).env("MIRIFLAGS", MIRIFLAGS))?;
        println!("xtask: miri {} took {:.0} s", args.join(" "), started.elapsed().as_secs_f64());
    }
    println!("xtask: miri: no undefined behaviour in {} runs", runs.len());
    Ok(())
}
