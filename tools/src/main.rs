//! `cargo xtask <command>`: project automation. Commands:
//!
//! - `reproduce`: the main job; the native comparison table, then this machine's FMUs
//!   (`package --host-only`), then the FMU-based comparison in Python
//!   (`tools/paper_comparison.py`), then the report's PNG plots (`tools/report_plots.py`),
//!   writing to `results/`. Needs rustup, Python 3 with venv and a C compiler, nothing else.
//! - `test`: first installs what the tests need ([`setup`]: rustup targets, Debian packages),
//!   then formatting and clippy checks, the `no_std` build of `vcm_adrc` for
//!   `thumbv7em-none-eabihf` ([`nostd`]), then every test, Rust and Python, and the firmware's
//!   checks under QEMU ([`firmware`]); pytest writes `COMPATIBILITY.md` from the outcomes.
//!   Beside every phase, the soundness lane: Miri on the layer's C ABI tests ([`miri`]), the
//!   sanitizers ([`sanitize`]), a short run of each fuzz target and the fuzzing negative
//!   control ([`fuzz`]), Miri on the boundary tests of one FMU per face.
//! - `setup`: only the first step of `test`, installing what the tests need.
//! - `nostd`: only the `no_std` checks of `test`.
//! - `firmware`: the controllers as firmware for a Cortex-M4F, run under QEMU on the FMUs'
//!   recorded closed loops: their commands against the FMUs' and this host's, and the cost on
//!   the emulated core, into `target/firmware/report.md` ([`firmware`]).
//! - `miri`: the tests that call the exported C functions from Rust, under Miri ([`miri`]; `test`
//!   runs the layer's C ABI tests of it).
//! - `sanitize`: the C closed-loop host under ASan, UBSan and LSan with the FMU libraries built
//!   with ASan ([`sanitize`]; `test` runs it in its soundness lane).
//! - `fuzz [--seconds N] [--runs N] [--fmu ID|all] [--target T] [--merge] [--negative-control]`:
//!   the coverage-guided fuzz targets of `tests/fuzz` under libFuzzer and ASan on any FMU of
//!   the workspace, by model identifier (default `VcmQuarterCar`; [`fuzz`]).
//! - `package [--host-only] [--fmu ID]... [--out DIR]`: builds the FMUs of the workspace
//!   ([`fmus`]: every crate with `[package.metadata.fmu]`) into `target/fmu/<Id>.fmu` (or
//!   DIR), with binaries for linux64, win64, win32 and darwin64 ([`package::PLATFORMS`]), all
//!   linked by zig; `--host-only` for this machine only, `--fmu` for those named only,
//!   `--examples` for the examples (the re-implemented Reference FMUs of `fmu/examples/`) into
//!   `target/fmu/examples/`.
//! - `new-fmu ID`: a new FMU crate, `fmu/<id in snake case>/`, with a small model to replace
//!   by one's own; it builds, packages and validates as it is ([`new_fmu`]).
//! - `codegen`: regenerates every checked-in generated file (C header, model descriptions).
//! - `venv`: creates or updates `.venv` only.
//! - `sweep STUDY.toml --out DIR [--workers N] [--scheduler tcp://HOST:PORT] [--engine fmu|fmpy|native]`:
//!   packages the FMUs (and builds the engines `cosim_master` and `sweep_cases` in release), then runs
//!   `tools/sweep.py` in `.venv` with the remaining arguments.
//!
//! Python tools run in a project virtual environment, `.venv`, created on first use from the
//! pinned `tools/requirements.txt` (see [`venv`]).

mod archive;
mod docs;
mod firmware;
mod fmus;
mod fuzz;
mod miri;
mod new_fmu;
mod nostd;
mod package;
mod sanitize;
mod setup;
mod ssp;
mod venv;

use std::env;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use std::time::Instant;

type DynError = Box<dyn std::error::Error>;

const USAGE: &str = "usage: cargo xtask <reproduce | test | setup | nostd | firmware | miri | sanitize | fuzz [--seconds N] [--fmu ID|all] [--target T] [--merge] [--negative-control] | package [--host-only] [--examples] [--fmu ID]... [--out DIR] | new-fmu ID | codegen | venv | sweep STUDY.toml --out DIR [--workers N] [--scheduler tcp://HOST:PORT] [--engine fmu|fmpy|native]>";

fn main() -> ExitCode {
    match try_main() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("xtask: {e}");
            ExitCode::FAILURE
        }
    }
}

fn try_main() -> Result<(), DynError> {
    let task = env::args().nth(1);
    match task.as_deref() {
        Some("reproduce") => reproduce(),
        Some("test") => test(),
        Some("setup") => setup_for_tests(),
        Some("nostd") => nostd::check(),
        Some("firmware") => firmware::check(false),
        Some("miri") => miri::check(),
        Some("sanitize") => sanitize::check(),
        Some("fuzz") => fuzz::check(&fuzz::Options::parse(env::args().skip(2).collect())?),
        Some("package") => package_command(env::args().skip(2).collect()),
        Some("new-fmu") => new_fmu::create(env::args().skip(2).collect()),
        Some("codegen") => codegen(),
        Some("venv") => venv::ensure(venv::Purpose::All).map(drop),
        Some("sweep") => sweep(env::args().skip(2).collect()),
        Some("help" | "--help" | "-h") => {
            println!("{USAGE}");
            Ok(())
        }
        _ => Err(USAGE.into()),
    }
}

/// The workspace root (this crate lives in `tools/`).
fn project_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().map(Path::to_path_buf).unwrap_or_default()
}

/// Cargo's target directory: `$CARGO_TARGET_DIR` if set, else `<root>/target`.
fn target_dir() -> PathBuf {
    match env::var_os("CARGO_TARGET_DIR") {
        Some(dir) => project_root().join(dir),
        None => project_root().join("target"),
    }
}

/// Where `package` writes the `.fmu` files.
fn fmu_dir() -> PathBuf {
    target_dir().join("fmu")
}

fn cargo() -> Command {
    let mut command = Command::new(env::var_os("CARGO").unwrap_or_else(|| "cargo".into()));
    command.current_dir(project_root());
    command
}

/// The nightly toolchain of `miri`, `sanitize` and `fuzz` (their tools are nightly-only),
/// pinned so that a new nightly cannot change what CI runs.
const NIGHTLY: &str = "nightly-2026-11-11";

/// `rustup run NIGHTLY cargo ...` (for `miri`, `sanitize` and `fuzz`), with the variables cargo set for
/// xtask's stable toolchain removed, so the nightly cargo uses its own compiler.
fn nightly_cargo() -> Command {
    let mut command = Command::new("rustup");
    command.current_dir(project_root()).args(["run", NIGHTLY, "cargo"]);
    for var in ["CARGO", "RUSTC", "RUSTDOC", "RUSTUP_TOOLCHAIN", "RUSTC_WRAPPER"] {
        command.env_remove(var);
    }
    command
}

/// Installs the pinned nightly toolchain with `components`, if they are not there yet
/// (rustup does nothing for what is installed).
fn ensure_nightly(components: &[&str]) -> Result<(), DynError> {
    let mut install = Command::new("rustup");
    install.args(["toolchain", "install", NIGHTLY, "--profile", "minimal"]);
    for component in components {
        install.args(["--component", component]);
    }
    run(&mut install)
}

/// Runs `command`, failing with its description if it fails.
fn run(command: &mut Command) -> Result<(), DynError> {
    let status = command.status().map_err(|e| format!("{command:?}: {e}"))?;
    if status.success() { Ok(()) } else { Err(format!("{command:?} failed ({status})").into()) }
}

/// `package [--host-only] [--fmu ID]... [--out DIR]`.
fn package_command(args: Vec<String>) -> Result<(), DynError> {
    let (mut host_only, mut out, mut only, mut examples) = (false, None, Vec::new(), false);
    let mut args = args.into_iter();
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--host-only" => host_only = true,
            "--examples" => examples = true,
            "--fmu" => only
                .push(fmus::named(&args.next().ok_or(format!("package: --fmu needs a model identifier; {USAGE}"))?)?),
            "--out" => {
                out = Some(
                    env::current_dir()?.join(args.next().ok_or(format!("package: --out needs a folder; {USAGE}"))?),
                )
            }
            other => return Err(format!("package: unknown option {other}; {USAGE}").into()),
        }
    }
    // The examples alone go into their own folder: the main job and the tests' FMUs stay apart.
    let out = out.unwrap_or_else(|| if examples { fmu_dir().join("examples") } else { fmu_dir() });
    let chosen = match (only.is_empty(), examples) {
        (false, _) => only,
        (true, true) => fmus::examples()?,
        (true, false) => fmus::project()?,
    };
    package::package_these(&chosen, host_only, &out).map(drop)
}

fn reproduce() -> Result<(), DynError> {
    let started = Instant::now();
    let host =
        package::host_platform().ok_or("reproduce builds this machine's FMUs, and FMI 2.0 names no platform for it")?;
    // pip fills the venv while cargo compiles.
    let venv = std::thread::spawn(|| venv::ensure(venv::Purpose::Reproduce).map_err(|e| e.to_string()));
    // One build of everything the job runs: the native binaries and this machine's FMU libraries.
    let mut build = cargo();
    build.args(["build", "--quiet", "--release", "-p", "vcm_adrc"]);
    for fmu in fmus::project()? {
        build.args(["-p", &fmu.package]);
    }
    run(&mut build)?;
    let release = |bin: &str| target_dir().join("release").join(format!("{bin}{}", env::consts::EXE_SUFFIX));
    run(&mut Command::new(release("paper_comparison")))?;
    package::package(true, &fmu_dir())?;
    let python = venv.join().map_err(|_| "the venv thread panicked")??;
    let results = project_root().join("results");
    run(Command::new(&python)
        .current_dir(project_root())
        .arg(project_root().join("tools/paper_comparison.py"))
        .arg("--fmu-dir")
        .arg(fmu_dir())
        .arg("--out")
        .arg(&results))?;
    // The report's plots, from the native traces (the README and the book show the copies in docs/figures/).
    run(Command::new(&python)
        .current_dir(project_root())
        .arg(project_root().join("tools/report_plots.py"))
        .arg("--trace-bin")
        .arg(release("closed_loop_trace"))
        .arg("--out")
        .arg(&results))?;
    println!(
        "xtask: reproduce wrote {} in {:.0} s (after cargo built xtask itself); the FMUs in {} carry {host} \
         only, for this machine: `cargo xtask package` builds every platform (linux64, win64, win32, darwin64), \
         linked by zig (pinned, installed on first use), no cross compiler needed",
        results.display(),
        started.elapsed().as_secs_f64(),
        fmu_dir().display()
    );
    Ok(())
}

/// What the tests need from the machine: the rustup targets and the system packages.
fn setup_for_tests() -> Result<(), DynError> {
    setup::system_packages(setup::TEST_REQUIREMENTS)?;
    let targets: Vec<&str> = [nostd::TARGET].into_iter().chain(package::cross_targets()).collect();
    setup::rustup_targets(&targets)
}

fn test() -> Result<(), DynError> {
    let started = Instant::now();
    // Everything the tests need from the machine first, so a missing piece stops the run
    // before any long build.
    timed("setup", setup_for_tests)?;
    // The soundness lane, on the pinned nightly, beside every phase below (mostly one core:
    // Miri interprets on one thread, and the phases leave a core idle much of the time):
    // Miri on the layer's C ABI tests, the sanitizers, a short run of each coverage-guided fuzz
    // target on the plant and the fuzzing negative control, then Miri on the boundary tests of
    // one FMU per face. Reported, and failing the run, after pytest.
    let soundness = std::thread::spawn(|| {
        let lane = |name: &str, check: &dyn Fn() -> Result<(), DynError>| {
            let started = Instant::now();
            let result = check().map_err(|e| format!("{name}: {e}"));
            println!("xtask: {name} (the soundness lane) took {:.0} s", started.elapsed().as_secs_f64());
            result
        };
        let fuzz_options = fuzz::Options { seconds: CI_FUZZ_SECONDS, ..fuzz::Options::ci() };
        [
            lane("miri on the layer's C ABI tests", &miri::check_abi),
            lane("sanitize", &sanitize::check),
            lane("fuzz", &|| fuzz::check(&fuzz_options)),
            // Last, beside pytest, which leaves a core idle.
            lane("miri on the boundary tests of one FMU per face", &miri::check_boundary),
        ]
        .into_iter()
        .collect::<Result<Vec<()>, String>>()
        .map(drop)
    });
    // pip fills `.venv` (mostly downloads and unpacking) while cargo compiles; pytest waits for it.
    let venv_fill = std::thread::spawn(|| {
        let started = Instant::now();
        let result = venv::ensure(venv::Purpose::All).map_err(|e| e.to_string());
        println!("xtask: venv (beside the Rust phases) took {:.0} s", started.elapsed().as_secs_f64());
        result
    });
    timed("fmt and clippy", || {
        run(cargo().args(["fmt", "--all", "--check"]))?;
        run(cargo().args(["clippy", "--quiet", "--workspace", "--all-targets", "--", "-D", "warnings"]))
    })?;
    timed("no_std checks", nostd::check)?;
    timed("Rust tests", || {
        // tests/rust_fmi needs the packaged FMUs: its unit tests run with it, after packaging
        // (and so its `fmi` dependency is built once, not a second time with the workspace's
        // features).
        run(cargo().args(["test", "--workspace", "--exclude", "rust_fmi_check"]))?;
        run(cargo().args(["test", "--quiet", "-p", "vcm_adrc", "--bench", "step_cost"])) // each criterion benchmark once
    })?;
    let fmus = timed("package", || {
        // The examples (the re-implemented Reference FMUs) for this machine only, into
        // target/fmu/examples/, for tests/python/test_reference_examples.py.
        package::package_these(&fmus::examples()?, true, &fmu_dir().join("examples"))?;
        package::package(false, &fmu_dir())
    })?;
    // The FMI 3.0 FMUs: beside the FMI 2.0 ones, with the same file names; and the controllers
    // that add Scheduled Execution, in fmi3/scheduled/, for the host's matrix and fuzzer.
    let fmi3_fmus: Vec<PathBuf> =
        fmus.iter().filter_map(|f| f.file_name()).map(|name| fmu_dir().join("fmi3").join(name)).collect();
    let scheduled = fmu_dir().join("fmi3").join(package::SCHEDULED_DIR);
    let all_fmi3: Vec<PathBuf> = fmi3_fmus
        .iter()
        .cloned()
        .chain(fmi3_fmus.iter().filter_map(|f| f.file_name()).map(|name| scheduled.join(name)).filter(|p| p.is_file()))
        .collect();
    // The packaged FMUs through an independent importer (fmu/host): every function in every
    // state and the bad inputs, regenerating docs/boundary.md and docs/boundary_fmi3.md, then a
    // short fuzz, for each standard. Their failures are reported after pytest, so one run shows
    // everything.
    let host = |args: &[&str], fmus: &[PathBuf]| {
        run(cargo().args(["run", "--release", "--quiet", "-p", "fmi_host", "--"]).args(args).args(fmus))
    };
    let (matrix, fuzz) = timed("fmi_host", || {
        let matrix2 = host(&["matrix", "--out", "docs/boundary.md"], &fmus);
        let fuzz2 = host(&["fuzz", "--sequences", "3000", "--seed", "1"], &fmus);
        let matrix3 = host(&["matrix3", "--out", "docs/boundary_fmi3.md"], &all_fmi3);
        let fuzz3 = host(&["fuzz3", "--sequences", "3000", "--seed", "1"], &all_fmi3);
        Ok::<_, DynError>((matrix2.and(matrix3), fuzz2.and(fuzz3)))
    })?;
    // The same on the examples (the re-implemented Reference FMUs packaged above), into
    // docs/boundary_examples.md and docs/boundary_examples_fmi3.md; failing the run alike.
    let (matrix, fuzz) = timed("fmi_host on the examples", || {
        let names: Vec<String> = fmus::examples()?.iter().map(|e| format!("{}.fmu", e.id)).collect();
        let examples3: Vec<PathBuf> =
            names.iter().map(|name| fmu_dir().join("examples").join("fmi3").join(name)).collect();
        // An FMI 3.0-only example (StateSpace) has no FMI 2.0 FMU.
        let examples: Vec<PathBuf> =
            names.iter().map(|name| fmu_dir().join("examples").join(name)).filter(|f| f.is_file()).collect();
        let matrix2 = host(&["matrix", "--out", "docs/boundary_examples.md"], &examples);
        let fuzz2 = host(&["fuzz", "--sequences", "3000", "--seed", "1"], &examples);
        let matrix3 = host(&["matrix3", "--out", "docs/boundary_examples_fmi3.md"], &examples3);
        let fuzz3 = host(&["fuzz3", "--sequences", "3000", "--seed", "1"], &examples3);
        Ok::<_, DynError>((matrix.and(matrix2).and(matrix3), fuzz.and(fuzz2).and(fuzz3)))
    })?;
    // The FMI 3.0 FMUs through rust-fmi, an FMI 3.0 importer independent of this project
    // (`tests/rust_fmi`); reported after pytest as well, and failing the run as the host's do.
    let rust_fmi = timed("rust-fmi", || {
        Ok::<_, DynError>(run(cargo().args(["test", "--quiet", "-p", "rust_fmi_check"])).and_then(|()| {
            run(cargo()
                .args(["run", "--quiet", "-p", "rust_fmi_check", "--", "--reference"])
                .arg(project_root().join("reference"))
                .args(&fmi3_fmus))
        }))
    })?;
    let (native, master) = build_sweep_engines()?;
    // The firmware on the emulated Cortex-M4F against the FMUs packaged above; reported after
    // pytest and failing the run, as the importers' verdicts do.
    let firmware = timed("firmware", || Ok::<_, DynError>(firmware::check(true)))?;
    let python = timed("waiting for venv", || match venv_fill.join() {
        Ok(result) => result.map_err(Into::into),
        Err(_) => Err::<PathBuf, DynError>("the venv thread panicked".into()),
    })?;
    let zig = venv::zig_tools()?; // the Windows test host is compiled by the same zig
    // fmi_host's outcomes go into COMPATIBILITY.md, which pytest writes at the end.
    let outcome = |r: &Result<(), DynError>| if r.is_ok() { "passed" } else { "failed" };
    // The benchmark tests build the FMUs unstripped for callgrind (a minute of compiling): that
    // build starts now, beside the other tests, which leave a core idle; test_benchmarks.py runs
    // last, and its cargo waits for the build if it is not done.
    let prebuild = std::thread::spawn(|| {
        run(Command::new("bash").current_dir(project_root()).args(["benches/call_cost_split.sh", "--build-only"]))
            .map_err(|e| e.to_string())
    });
    let mut test_files: Vec<String> = fs::read_dir(project_root().join("tests/python"))?
        .filter_map(|entry| entry.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
        .filter(|name| name.starts_with("test_") && name.ends_with(".py"))
        .collect();
    test_files.sort_by_key(|name| (name == "test_benchmarks.py", name.clone()));
    let test_paths: Vec<String> = test_files.iter().map(|name| format!("tests/python/{name}")).collect();
    timed("pytest", || {
        run(Command::new(&python)
            .current_dir(project_root())
            .args(["-m", "pytest"])
            .args(&test_paths)
            .args(["-q", "--durations=15"])
            .env("FMU_DIR", fmu_dir())
            .env("FMI_HOST_MATRIX", outcome(&matrix))
            .env("FMI_HOST_FUZZ", outcome(&fuzz))
            .env("RUST_FMI_CHECK", outcome(&rust_fmi))
            .env("SWEEP_NATIVE_BIN", native)
            .env("SWEEP_MASTER_BIN", master)
            .env("ZIG_PYTHON", &zig)
            .env("PROJECT_ROOT", project_root()))
    })?;
    if let Ok(Err(e)) = prebuild.join() {
        println!("xtask: the benchmarks' unstripped prebuild failed ({e}); their tests built it themselves");
    }
    let soundness: Result<(), DynError> = match soundness.join() {
        Ok(result) => result.map_err(Into::into),
        Err(_) => Err("the soundness lane panicked".into()),
    };
    println!("xtask: test took {:.0} s in all", started.elapsed().as_secs_f64());
    // The independent importers' verdicts, reported in COMPATIBILITY.md, fail the run too, as
    // does the soundness lane.
    matrix.and(fuzz).and(rust_fmi).and(firmware).and(soundness)
}

/// Seconds of each fuzz target in `test` (the negative control has its own limit).
const CI_FUZZ_SECONDS: u64 = 15;

/// Runs one phase of `test` and prints how long it took (CI's cost, phase by phase).
fn timed<T>(phase: &str, body: impl FnOnce() -> Result<T, DynError>) -> Result<T, DynError> {
    let started = Instant::now();
    let result = body();
    println!("xtask: {phase} took {:.0} s", started.elapsed().as_secs_f64());
    result
}

/// The engines of `tools/sweep.py` in release, built in one cargo call: the native one
/// (`sweep_cases`) and the fmu engine's co-simulation master (`cosim_master`).
fn build_sweep_engines() -> Result<(PathBuf, PathBuf), DynError> {
    run(cargo().args([
        "build",
        "--quiet",
        "--release",
        "--package",
        "vcm_adrc",
        "--package",
        "cosim_master",
        // The bin filter applies to every package named: both binaries are named.
        "--bin",
        "sweep_cases",
        "--bin",
        "cosim_master",
    ]))?;
    Ok((target_dir().join("release/sweep_cases"), target_dir().join("release/cosim_master")))
}

fn sweep(args: Vec<String>) -> Result<(), DynError> {
    if args.is_empty() {
        return Err(USAGE.into());
    }
    package::package(false, &fmu_dir())?;
    let (native, master) = build_sweep_engines()?;
    let python = venv::ensure(venv::Purpose::All)?;
    // Relative paths in the arguments are the caller's, as with any command.
    let caller = env::current_dir()?;
    run(Command::new(python)
        .current_dir(caller)
        .arg(project_root().join("tools/sweep.py"))
        .args(&args)
        .env("FMU_DIR", fmu_dir())
        .env("SWEEP_NATIVE_BIN", native)
        .env("SWEEP_MASTER_BIN", master))
}

/// Regenerates every checked-in generated file: each test that keeps one current rewrites it
/// when `UPDATE_GENERATED=1` is set.
fn codegen() -> Result<(), DynError> {
    let fmus = fmus::all()?;
    let tests =
        [("fmi_export", "header")].into_iter().chain(fmus.iter().map(|f| (f.package.as_str(), "model_description")));
    for (package, test) in tests {
        println!("xtask: regenerating via {package} --test {test}");
        run(cargo().args(["test", "--quiet", "-p", package, "--test", test]).env("UPDATE_GENERATED", "1"))?;
    }
    Ok(())
}
