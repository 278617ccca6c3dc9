//! `fmi-host`: checks FMI 2.0 co-simulation FMUs as an independent importer.
//!
//! ```text
//! fmi-host matrix [--out FILE] FMU...
//! fmi-host fuzz [--sequences N] [--seed S] [--calls M] [--call-timeout SECONDS] FMU...
//! fmi-host matrix3 [--out FILE] FMU...        (FMI 3.0 FMUs)
//! fmi-host fuzz3 [--sequences N] [--seed S] [--calls M] [--call-timeout SECONDS] FMU...   (FMI 3.0 FMUs)
//! ```
//! Exits 1 if any expectation fails (each failure is printed), 2 on a usage or load error.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use fmi_host::fmu3::Fmu3;
use fmi_host::{Fmu, fuzz, fuzz_driver, fuzz3, matrix_report, matrix3};

const USAGE: &str = "usage: fmi-host matrix [--out FILE] FMU...
       fmi-host fuzz [--sequences N] [--seed S] [--calls M] [--call-timeout S] FMU...
       fmi-host matrix3 [--out FILE] FMU...          (FMI 3.0 FMUs)
       fmi-host fuzz3 [--sequences N] [--seed S] [--calls M] [--call-timeout S] FMU...   (FMI 3.0 FMUs)";

fn main() -> ExitCode {
    match run() {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(1),
        Err(e) => {
            eprintln!("fmi-host: {e}");
            ExitCode::from(2)
        }
    }
}

/// The options and FMU paths after the subcommand.
struct Args {
    options: Vec<(String, String)>,
    fmus: Vec<PathBuf>,
}

fn parse(args: &[String], known: &[&str]) -> Result<Args, String> {
    let mut parsed = Args { options: Vec::new(), fmus: Vec::new() };
    let mut it = args.iter();
    while let Some(a) = it.next() {
        if let Some(name) = a.strip_prefix("--") {
            if !known.contains(&name) {
                return Err(format!("unknown option --{name}\n{USAGE}"));
            }
            let value = it.next().ok_or_else(|| format!("--{name} needs a value"))?;
            parsed.options.push((name.to_owned(), value.clone()));
        } else {
            parsed.fmus.push(PathBuf::from(a));
        }
    }
    if parsed.fmus.is_empty() {
        return Err(format!("no FMU given\n{USAGE}"));
    }
    Ok(parsed)
}

impl Args {
    fn get(&self, name: &str) -> Option<&str> {
        self.options.iter().rev().find(|(n, _)| n == name).map(|(_, v)| v.as_str())
    }

    fn number<T: std::str::FromStr>(&self, name: &str, default: T) -> Result<T, String> {
        self.get(name).map_or(Ok(default), |v| v.parse().map_err(|_| format!("--{name} {v}: not a number")))
    }

    fn load(&self) -> Result<Vec<Fmu>, String> {
        self.fmus.iter().map(|p| Fmu::load(p)).collect()
    }

    fn load3(&self) -> Result<Vec<Fmu3>, String> {
        self.fmus.iter().map(|p| Fmu3::load(p)).collect()
    }

    /// The fuzzers' options (both standards take the same).
    fn fuzz_config(&self) -> Result<fuzz_driver::Config, String> {
        Ok(fuzz_driver::Config {
            sequences: self.number("sequences", 1000)?,
            seed: self.number("seed", 1)?,
            max_calls: self.number("calls", 64)?,
            call_timeout: std::time::Duration::from_secs_f64(self.number("call-timeout", 10.0)?),
        })
    }

    /// A matrix's end: its markdown written ([`Args::write_out`]), a line with the number of
    /// FMUs, `counts`, the failures and `more`, then each failure; whether there were none.
    fn finish(
        &self,
        command: &str,
        markdown: &str,
        fmus: usize,
        counts: &str,
        failures: &[String],
        more: &str,
    ) -> Result<bool, String> {
        self.write_out(command, markdown)?;
        println!("fmi-host {command}: {fmus} FMUs, {counts}, {} failures{more}", failures.len());
        for f in failures {
            eprintln!("FAIL {f}");
        }
        Ok(failures.is_empty())
    }

    /// The command line as the generated file names it.
    fn shown(&self, command: &str) -> String {
        let names: Vec<String> = self.fmus.iter().map(|p| shown_path(p)).collect();
        match self.get("out") {
            Some(out) => format!("fmi-host {command} --out {} {}", shown_path(Path::new(out)), names.join(" ")),
            None => format!("fmi-host {command} {}", names.join(" ")),
        }
    }

    /// Writes `text` to `--out` (creating its directory), else prints it.
    fn write_out(&self, command: &str, text: &str) -> Result<(), String> {
        match self.get("out") {
            Some(out) => {
                if let Some(dir) = Path::new(out).parent().filter(|d| !d.as_os_str().is_empty()) {
                    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
                }
                std::fs::write(out, text).map_err(|e| format!("{out}: {e}"))?;
                println!("fmi-host {command}: wrote {out}");
            }
            None => print!("{text}"),
        }
        Ok(())
    }
}

/// The options `fuzz` and `fuzz3` take.
const FUZZ_OPTIONS: &[&str] = &["sequences", "seed", "calls", "call-timeout"];

/// Prints a fuzzer's report; whether every check held.
fn printed((text, ok): (String, bool)) -> Result<bool, String> {
    print!("{text}");
    Ok(ok)
}

fn run() -> Result<bool, String> {
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let Some((command, rest)) = argv.split_first() else {
        return Err(USAGE.into());
    };
    match command.as_str() {
        "matrix" => {
            let args = parse(rest, &["out"])?;
            let fmus = args.load()?;
            let report = matrix_report::run(&fmus, &args.shown("matrix"));
            let counts = format!(
                "{} co-simulation and {} Model Exchange call × state cells, {} bad inputs",
                report.cells, report.me_cells, report.bad_inputs
            );
            args.finish("matrix", &report.markdown, fmus.len(), &counts, &report.failures, "")
        }
        "fuzz" => {
            let args = parse(rest, FUZZ_OPTIONS)?;
            printed(fuzz::run(args.load()?, &args.fuzz_config()?))
        }
        "matrix3" => {
            let args = parse(rest, &["out"])?;
            let fmus = args.load3()?;
            let started = std::time::Instant::now();
            let report = matrix3::run(&fmus, &args.shown("matrix3"));
            let counts = format!("{} call × state cells, {} bad inputs", report.cells, report.bad_inputs);
            let took = format!(", {:.1} s", started.elapsed().as_secs_f64());
            args.finish("matrix3", &report.markdown, fmus.len(), &counts, &report.failures, &took)
        }
        "fuzz3" => {
            let args = parse(rest, FUZZ_OPTIONS)?;
            printed(fuzz3::run(args.load3()?, &args.fuzz_config()?))
        }
        "help" | "--help" | "-h" => {
            println!("{USAGE}");
            Ok(true)
        }
        other => Err(format!("unknown command {other}\n{USAGE}")),
    }
}

/// A path as the generated file names it: relative to the working directory if it is below
/// it, else by its file name, so the header does not depend on the machine.
fn shown_path(path: &Path) -> String {
    let cwd = std::env::current_dir().unwrap_or_default();
    match path.strip_prefix(&cwd) {
        Ok(relative) => relative.display().to_string(),
        Err(_) if path.is_absolute() => {
            path.file_name().map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into_owned())
        }
        Err(_) => path.display().to_string(),
    }
}
