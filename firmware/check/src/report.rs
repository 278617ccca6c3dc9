//! The comparisons, the bounds they must keep, and the cost table.

use std::fmt::Write as _;
use std::path::Path;
use std::process::Command;

use vcm_firmware::{CALIBRATION_LOOPS, Kind, Precision};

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
pub fn write(recordings: &[Recording], runs: &[Run], size: &Size) -> (String, Vec<String>) {
    let mut failures = Vec::new();
    let mut out = String::new();
    let find = |i: usize, p: Precision| runs.iter().find(|r| r.recording == i && r.precision == p);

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
    let _ = writeln!(
        out,
        "| controller | scenario | samples | f64 firmware vs the closed loop's commands | f64 firmware vs f64 on this host | f32 firmware vs f32 on this host | f32 vs f64 firmware (replay) |"
    );
    let _ = writeln!(out, "|---|---|---|---|---|---|---|");
    for (i, rec) in recordings.iter().enumerate() {
        let (Some(double), Some(single)) = (find(i, Precision::Double), find(i, Precision::Single)) else {
            failures.push(format!("{} {}: a run is missing", rec.kind.name(), rec.scenario));
            continue;
        };
        let against_loop = difference(&double.mcu, &rec.commands);
        let double_host = difference(&double.mcu, &double.native);
        let single_host = difference(&single.mcu, &single.native);
        let precision = difference(&single.mcu, &double.mcu);
        let peak = double.mcu.iter().fold(0.0f64, |m, u| m.max(u.abs()));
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
        "Instructions per controller sample (`Controller::step`, the counter's own cost taken off), over every sample of the four scenarios; stack: the deepest the painted stack went over the whole run.\n"
    );
    let _ = writeln!(
        out,
        "| controller | precision | mean | worst | worst in | the controller's stack [bytes] | the firmware's stack [bytes] |"
    );
    let _ = writeln!(out, "|---|---|---|---|---|---|---|");
    for kind in Kind::ALL {
        for precision in Precision::ALL {
            let mine: Vec<&Run> =
                runs.iter().filter(|r| r.precision == precision && recordings[r.recording].kind == kind).collect();
            let all: Vec<f64> = mine.iter().flat_map(|r| r.ticks.iter().map(|&t| instructions(t))).collect();
            let mean = all.iter().sum::<f64>() / all.len().max(1) as f64;
            let (worst, worst_in) = mine
                .iter()
                .map(|r| {
                    (r.ticks.iter().map(|&t| instructions(t)).fold(0.0, f64::max), recordings[r.recording].scenario)
                })
                .fold((0.0, ""), |a, b| if b.0 > a.0 { b } else { a });
            let stack = mine.iter().map(|r| r.trailer.stack_bytes).max().unwrap_or(0);
            let controller_stack = mine.iter().map(|r| r.trailer.controller_stack_bytes).max().unwrap_or(0);
            let _ = writeln!(
                out,
                "| {} | {} | {mean:.0} | {worst:.0} | {worst_in} | {controller_stack} | {stack} |",
                kind.name(),
                precision.name()
            );
        }
    }
    let _ = writeln!(
        out,
        "\nThe firmware (`size`, every controller in both precisions): {} bytes of flash (text {} + data {}), {} bytes of static RAM (data {} + bss {}).",
        size.text + size.data,
        size.text,
        size.data,
        size.data + size.bss,
        size.data,
        size.bss
    );
    (out, failures)
}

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
