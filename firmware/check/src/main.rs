//! `firmware_check --elf FIRMWARE --variants DIR --master COSIM_MASTER --fmu-dir DIR --out DIR`: the firmware
//! (`vcm_firmware`, built for `thumbv7em-none-eabihf`) under QEMU on the paper's scenarios, its
//! commands against the FMUs' and against the same code on this host, and what it costs on the
//! emulated core. `cargo xtask firmware` builds everything and runs this.
//!
//! 1. Record: the FMU closed loops (`cosim_master`, RoadProfile + controller FMU + VcmQuarterCar,
//!    1 ms) of ADRC and PID on step, bump, cam and ISO road write what each controller read and
//!    commanded at every sample; the linear ADRC, which has no FMU, is recorded from the
//!    library's native closed loop ([`record`]).
//! 2. Replay: each sequence through the firmware in f64 and in f32, under QEMU and natively
//!    ([`replay`]).
//! 3. Compare and cost ([`report`]): fails if a bound is broken; writes `report.md`.

mod record;
mod replay;
mod report;

use std::path::PathBuf;
use std::process::ExitCode;

type DynError = Box<dyn std::error::Error>;

/// What the command line names.
struct Paths {
    elf: PathBuf,
    /// Builds of one controller in one precision each, named `<controller>-<precision>`.
    variants: PathBuf,
    master: PathBuf,
    fmu_dir: PathBuf,
    out: PathBuf,
}

fn parse(args: &[String]) -> Result<Paths, String> {
    let named = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1))
            .map(PathBuf::from)
            .ok_or_else(|| format!("missing {flag} PATH"))
    };
    Ok(Paths {
        elf: named("--elf")?,
        variants: named("--variants")?,
        master: named("--master")?,
        fmu_dir: named("--fmu-dir")?,
        out: named("--out")?,
    })
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let paths = match parse(&args) {
        Ok(paths) => paths,
        Err(e) => {
            eprintln!(
                "firmware_check: {e}\nusage: firmware_check --elf ELF --variants DIR --master COSIM_MASTER --fmu-dir DIR --out DIR"
            );
            return ExitCode::from(2);
        }
    };
    match run(&paths) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("firmware_check: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run(paths: &Paths) -> Result<(), DynError> {
    std::fs::create_dir_all(&paths.out)?;
    let recordings = record::all(&paths.master, &paths.fmu_dir, &paths.out.join("recorded"))?;
    let runs = replay::all(&paths.elf, &recordings, &paths.out.join("runs"))?;
    let size = report::elf_size(&paths.elf)?;
    let mut variants = Vec::new();
    for entry in std::fs::read_dir(&paths.variants)? {
        let path = entry?.path();
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        variants.push((name, report::elf_size(&path)?));
    }
    variants.sort_by(|a, b| a.0.cmp(&b.0));
    let (text, failures) = report::write(&recordings, &runs, &size, &variants);
    std::fs::write(paths.out.join("report.md"), &text)?;
    println!("{text}");
    println!("firmware_check: wrote {}", paths.out.join("report.md").display());
    if failures.is_empty() { Ok(()) } else { Err(failures.join("\n").into()) }
}
