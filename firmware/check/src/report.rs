//! The comparisons, the bounds they must keep, and the cost table.

use std::fmt::Write as _;
use std::path::Path;
use std::process::Command;

use vcm_adrc::metrics::Metrics;
use vcm_adrc::plant::PlantOutputs;
use vcm_adrc::simulate::Sample;
use vcm_firmware::{CALIBRATION_LOOPS, Kind, Mode, Output, Precision, Road};

use crate::DynError;
use crate::record::{Recording, SAMPLE_TIME};
use crate::replay::{ICOUNT_SHIFT, Run, ticks_per_instruction};
use vcm_adrc::adrc::AdrcParams;

/// The firmware's memory by `size` (Berkeley): flash is text + data, static RAM data + bss.
#[derive(Debug)]
pub struct Size {
    pub text: u64,
    pub data: u64,
    pub bss: u64,
}

pub fn elf_size(elf: &Path) -> Result<Size, DynError> {
    let out = Command::new("size").arg(elf).output().map_err(|e| format!("size: {e} (apt install binutils)"))?;
    let text = String::from_utf8(out.stdout)?;
    let numbers: Vec<u64> =
        text.lines().nth(1).unwrap_or("").split_whitespace().take(3).map(str::parse).collect::<Result<_, _>>()?;
    match numbers[..] {
        [text, data, bss] if out.status.success() => Ok(Size { text, data, bss }),
        _ => Err(format!("size {}: {text}", elf.display()).into()),
    }
}

/// How two command sequences differ.
struct Difference {
    identical: usize,
    samples: usize,
    largest: f64,
}

fn difference(a: &[f64], b: &[f64]) -> Difference {
    let identical = a.iter().zip(b).filter(|(x, y)| x.to_bits() == y.to_bits()).count();
    let largest = a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    Difference { identical, samples: a.len().max(b.len()), largest }
}

impl Difference {
    fn cell(&self) -> String {
        if self.identical == self.samples {
            "bit for bit".into()
        } else {
            format!("{} of {} differ, by at most {:.1e} V", self.samples - self.identical, self.samples, self.largest)
        }
    }
}

fn instructions(ticks: u32) -> f64 {
    ticks as f64 / ticks_per_instruction()
}

/// The report and the broken bounds.
pub fn write(
    recordings: &[Recording],
    runs: &[Run],
    size: &Size,
    variants: &[(String, Size)],
) -> (String, Vec<String>) {
    let mut failures = Vec::new();
    let mut out = String::new();
    let find = |i: usize, p: Precision| runs.iter().find(|r| r.recording == Some(i) && r.header.precision == p);

    // The counter first: if it does not count instructions, nothing below means anything.
    let expected = 2 * CALIBRATION_LOOPS;
    for run in runs {
        let counted = instructions(run.trailer.calibration_ticks);
        // The loop's call adds a few instructions (the count's setup, the branch and the return).
        if !(0.0..=8.0).contains(&(counted - expected as f64)) {
            failures
                .push(format!("the counter's calibration: {counted:.1} instructions counted for a loop of {expected}"));
        }
    }
    let _ = writeln!(out, "# The controllers as firmware\n");
    let _ = writeln!(
        out,
        "QEMU `mps2-an386` (Cortex-M4F), `-icount shift={ICOUNT_SHIFT}`; SysTick on the 25 MHz board clock, \
         {:.1} ticks per instruction. Counter check: a loop of {expected} instructions and its call counted as {:.1}.\n",
        ticks_per_instruction(),
        runs.first().map(|r| instructions(r.trailer.calibration_ticks)).unwrap_or(f64::NAN)
    );

    let _ = writeln!(out, "## Commands, sample by sample\n");
    table_head(
        &mut out,
        &[
            "controller",
            "scenario",
            "samples",
            "f64 firmware vs the closed loop's commands",
            "f64 firmware vs f64 on this host",
            "f32 firmware vs f32 on this host",
            "f32 vs f64 firmware (replay)",
        ],
    );
    for (i, rec) in recordings.iter().enumerate() {
        let (Some(double), Some(single)) = (find(i, Precision::Double), find(i, Precision::Single)) else {
            failures.push(format!("{} {}: a run is missing", rec.kind.name(), rec.scenario));
            continue;
        };
        let (double_mcu, single_mcu) = (Run::commands(&double.mcu), Run::commands(&single.mcu));
        let against_loop = difference(&double_mcu, &rec.commands);
        let double_host = difference(&double_mcu, &Run::commands(&double.native));
        let single_host = difference(&single_mcu, &Run::commands(&single.native));
        let precision = difference(&single_mcu, &double_mcu);
        let peak = double_mcu.iter().fold(0.0f64, |m, u| m.max(u.abs()));
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} ({}) | {} | {} | at most {:.1e} V, {:.1e} of the peak {:.1} V |",
            rec.kind.name(),
            rec.scenario,
            rec.measured.len(),
            against_loop.cell(),
            rec.source,
            double_host.cell(),
            single_host.cell(),
            precision.largest,
            precision.largest / peak,
            peak
        );
        for (what, d, bound) in [
            ("f64 firmware against the closed loop", &against_loop, f64_bound(rec.kind)),
            ("f64 firmware against f64 on the host", &double_host, f64_bound(rec.kind)),
            ("f32 firmware against f32 on the host", &single_host, F32_BOUND),
        ] {
            if d.largest.is_nan() || d.largest > bound || d.samples != rec.measured.len() {
                failures.push(format!(
                    "{} {}: {what}: {} (bound {bound:e} V)",
                    rec.kind.name(),
                    rec.scenario,
                    d.cell()
                ));
            }
        }
    }

    let _ = writeln!(out, "\n{}", construction_powers());
    let _ = writeln!(out, "\n## Cost on the emulated core\n");
    let _ = writeln!(
        out,
        "Instructions per controller sample (`Controller::step` on the recorded sequences, the counter's own cost taken off), over every sample of the four scenarios. Stack, from a painted stack: below the call of `vcm_firmware::run` (the controller, its construction and the sample loop), and the firmware's deepest over the whole run (with the semihosting I/O).\n"
    );
    table_head(
        &mut out,
        &[
            "controller",
            "precision",
            "mean",
            "worst",
            "worst in",
            "stack below `run` [bytes]",
            "stack, whole firmware [bytes]",
        ],
    );
    for kind in Kind::ALL {
        for precision in Precision::ALL {
            let mine: Vec<&Run> = runs
                .iter()
                .filter(|r| r.header.precision == precision && r.header.kind == kind && r.recording.is_some())
                .collect();
            let all: Vec<f64> = mine.iter().flat_map(|r| r.mcu.iter().map(|o| instructions(o.ticks))).collect();
            let mean = all.iter().sum::<f64>() / all.len().max(1) as f64;
            let (worst, worst_in) = mine
                .iter()
                .map(|r| (r.mcu.iter().map(|o| instructions(o.ticks)).fold(0.0, f64::max), r.scenario))
                .fold((0.0, ""), |a, b| if b.0 > a.0 { b } else { a });
            let stack = mine.iter().map(|r| r.trailer.stack_bytes).max().unwrap_or(0);
            let run_stack = mine.iter().map(|r| r.trailer.run_stack_bytes).max().unwrap_or(0);
            let _ = writeln!(
                out,
                "| {} | {} | {mean:.0} | {worst:.0} | {worst_in} | {run_stack} | {stack} |",
                kind.name(),
                precision.name()
            );
        }
    }
    let _ = writeln!(
        out,
        "\nThe firmware (`size`; every controller in both precisions, the plant, the roads and the closed loop): {} bytes of flash (text {} + data {}); {} bytes of static RAM (data {} + bss {}), of which {} are the heap's arena (the replay's buffers; the closed loop's trace and random road).",
        size.text + size.data,
        size.text,
        size.data,
        size.data + size.bss,
        size.data,
        size.bss,
        vcm_firmware::HEAP_BYTES
    );
    let _ = writeln!(
        out,
        "\nOne controller in one precision, replay only (a build with the features of that controller and precision, without the closed loop; the semihosting I/O included):\n"
    );
    table_head(&mut out, &["build", "flash [bytes]", "static RAM besides the heap [bytes]"]);
    for (name, size) in variants {
        let _ = writeln!(
            out,
            "| {name} | {} | {} |",
            size.text + size.data,
            (size.data + size.bss).saturating_sub(vcm_firmware::HEAP_BYTES as u64)
        );
    }
    closed_loops(&mut out, &mut failures, runs);
    (out, failures)
}

/// The f32 controllers against the f64 ones in closed loop with the plant, all on the target,
/// and each loop against the same on this host.
fn closed_loops(out: &mut String, failures: &mut Vec<String>, runs: &[Run]) {
    let _ = writeln!(out, "\n## Closed loop on the emulated core: f32 against f64\n");
    let _ = writeln!(
        out,
        "The controller and the library's plant (f64, libm) on the target, 1 ms. Peak body displacement, 2 % settling time (the step) and peak voltage, f64 / f32; the largest difference in body displacement between the two loops; and each loop against the same code on this host.\n"
    );
    table_head(
        out,
        &[
            "controller",
            "scenario",
            "peak body [mm] f64 / f32",
            "settling [s] f64 / f32",
            "peak voltage [V] f64 / f32",
            "largest f32 - f64 body [m]",
            "target vs host, f64 / f32 body [m]",
        ],
    );
    let loop_of = |kind: Kind, road: Road, p: Precision| {
        runs.iter()
            .find(|r| r.header.kind == kind && r.header.mode == Mode::ClosedLoop(road) && r.header.precision == p)
    };
    for kind in Kind::ALL {
        for road in Road::ALL {
            let (Some(double), Some(single)) =
                (loop_of(kind, road, Precision::Double), loop_of(kind, road, Precision::Single))
            else {
                failures.push(format!("{} {road:?}: a closed loop is missing", kind.name()));
                continue;
            };
            let body = |o: &[Output]| -> Vec<f64> { o.iter().map(|o| o.body_displacement).collect() };
            let (m64, m32) = (metrics(double), metrics(single));
            let between = difference(&body(&double.mcu), &body(&single.mcu)).largest;
            let host64 = difference(&body(&double.mcu), &body(&double.native)).largest;
            let host32 = difference(&body(&single.mcu), &body(&single.native)).largest;
            let settle = |m: &Metrics| m.settling_time_2.map_or("-".to_string(), |t| format!("{t:.3}"));
            let _ = writeln!(
                out,
                "| {} | {} | {:.4} / {:.4} | {} / {} | {:.2} / {:.2} | {between:.1e} | {host64:.1e} / {host32:.1e} |",
                kind.name(),
                double.scenario,
                1e3 * m64.peak_body_displacement,
                1e3 * m32.peak_body_displacement,
                settle(&m64),
                settle(&m32),
                m64.peak_voltage,
                m32.peak_voltage,
            );
            for (what, d, bound) in [("f64", host64, LOOP_BOUND_F64), ("f32", host32, LOOP_BOUND_F32)] {
                if d.is_nan() || d > bound {
                    failures.push(format!(
                        "{} {}: the {what} closed loop on the target is {d:e} m from the host's (bound {bound:e} m)",
                        kind.name(),
                        double.scenario
                    ));
                }
            }
        }
    }
}

/// A Markdown table's header row and separator.
fn table_head(out: &mut String, columns: &[&str]) {
    let _ = writeln!(out, "| {} |\n|{}", columns.join(" | "), "---|".repeat(columns.len()));
}

/// The figures of merit of a closed loop's outputs.
fn metrics(run: &Run) -> Metrics {
    let trace: Vec<Sample> = run
        .mcu
        .iter()
        .enumerate()
        .map(|(k, o)| Sample {
            time: k as f64 * run.header.sample_time,
            setpoint: run.setpoint,
            road_height: 0.0,
            voltage: o.command,
            plant: PlantOutputs { body_displacement: o.body_displacement, ..PlantOutputs::default() },
        })
        .collect();
    Metrics::of(&trace)
}

/// Largest difference allowed between an f64 closed loop on the target and on this host \[m\]:
/// the plant there takes libm's functions and the no_std matrix exponential (a few 1e-15 m, as
/// `cargo xtask nostd` measures).
const LOOP_BOUND_F64: f64 = 1e-12;
/// The same for an f32 controller \[m\]: the plant's last-bit differences round some
/// measurements to the neighbouring f32, and from there the two loops differ by f32's own
/// rounding noise, the size of the f32 - f64 difference itself (up to 3e-8 m measured); bound as
/// `tests/single_precision.rs` bounds f32 against f64.
const LOOP_BOUND_F32: f64 = 1e-7;

/// Largest difference allowed in an f64 command \[V\]. The PID and the linear ADRC are bit for
/// bit: their samples are arithmetic, IEEE-rounded in software as on the host's FPU, and libm's
/// `exp` of the LADRC's pole agrees with glibc's. The ADRC's construction takes powers, one of
/// which libm rounds differently ([`construction_powers`]); every sample divides by it.
fn f64_bound(kind: Kind) -> f64 {
    if kind == Kind::Adrc { 1e-12 } else { 0.0 }
}
/// Largest difference allowed in an f32 command \[V\]: f32 arithmetic is IEEE on both FPUs and
/// libm's `sqrtf` is correctly rounded as the host's is; the gains are rounded from f64 values
/// that differ at most in the last bit of an f64.
const F32_BOUND: f64 = 0.0;

/// The powers the ADRC's construction takes (Table 3 at 1 ms), by glibc's `pow` (the FMUs') and
/// by libm's (the firmware's), as a Markdown table.
fn construction_powers() -> String {
    let (h, p) = (SAMPLE_TIME, AdrcParams::for_sample_time(SAMPLE_TIME));
    let powers = [
        ("h^1.5, of beta02 = 1/(1.6 h^1.5)", h, 1.5),
        ("h^2.2, of beta03 = 1/(8.6 h^2.2)", h, 2.2),
        ("ESO fal(e, alpha1, delta): delta^(1 - alpha1)", p.delta, 1.0 - p.alpha1),
        ("ESO fal(e, alpha2, delta): delta^(1 - alpha2)", p.delta, 1.0 - p.alpha2),
        ("NLSEF fal(e1, alpha11, delta1): delta1^(1 - alpha11)", p.delta1, 1.0 - p.alpha11),
        ("NLSEF fal(e2, alpha12, delta1): delta1^(1 - alpha12)", p.delta1, 1.0 - p.alpha12),
    ];
    let mut table = String::from(
        "Why the f64 ADRC differs: the powers its construction takes, by glibc (the FMUs) and by libm (the firmware); every other operation of a sample is IEEE-rounded alike.\n\n| power | glibc | libm | ulps apart |\n|---|---|---|---|\n",
    );
    for (what, x, y) in powers {
        let (glibc, libm) = (x.powf(y), libm::pow(x, y));
        let ulps = (glibc.to_bits() as i64 - libm.to_bits() as i64).unsigned_abs();
        let _ = writeln!(table, "| {what} | {glibc:e} | {libm:e} | {ulps} |");
    }
    table
}
