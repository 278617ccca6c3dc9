//! The native closed loop (`vcm_adrc::simulate::simulate`, the ADRC) for a given simulated
//! duration, for `benches/scaling.py`:
//!
//! `cargo run --release --example scaling -- <bump|cam> <seconds> <runs>`
//!
//! The scenario is `Scenario::bump()` or `Scenario::cam()` (saturated at 24 V) with its
//! duration replaced (the cam keeps turning, the road is flat after the bump). One untimed run
//! first, then per run one line
//!
//! `run <i> ns <time of simulate()> heap_peak <bytes> trace_bytes <bytes> x <last body displacement>`
//!
//! where heap_peak is the most heap the run held at once above what was live before it, counted
//! by a global allocator that wraps the system one (the trace `simulate` returns is most of it:
//! `trace_bytes` = its length times the size of one sample).

use std::alloc::{GlobalAlloc, Layout, System};
use std::hint::black_box;
use std::process::ExitCode;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use vcm_adrc::plant::PlantParams;
use vcm_adrc::simulate::{ControllerKind, Sample, Scenario, simulate};

/// The system allocator, counting the bytes live and the most live since the last reset.
struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

fn grew(bytes: usize) {
    let live = LIVE.fetch_add(bytes, Ordering::Relaxed) + bytes;
    PEAK.fetch_max(live, Ordering::Relaxed);
}

// SAFETY: every call is forwarded to `System` with the caller's arguments; the counters are
// only statistics.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: the caller's contract for `alloc` is `System.alloc`'s.
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            grew(layout.size());
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: the caller's contract for `dealloc` is `System.dealloc`'s.
        unsafe { System.dealloc(ptr, layout) };
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: the caller's contract for `realloc` is `System.realloc`'s.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
            grew(new_size);
        }
        p
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let parsed = match args.as_slice() {
        [scenario, seconds, runs] => {
            let scenario = match scenario.as_str() {
                "bump" => Some(Scenario::bump()),
                "cam" => Some(Scenario::cam()),
                _ => None,
            };
            scenario.zip(seconds.parse::<f64>().ok()).zip(runs.parse::<usize>().ok())
        }
        _ => None,
    };
    let Some(((scenario, seconds), runs)) = parsed else {
        eprintln!("usage: scaling <bump|cam> <seconds> <runs>");
        return ExitCode::from(2);
    };
    let scenario = Scenario { duration: seconds, ..scenario };
    let h = 1e-3;
    for run in 0..=runs {
        let mut controller = match ControllerKind::Adrc.build(h, scenario.voltage_limit) {
            Ok(c) => c,
            Err(e) => {
                eprintln!("scaling: {e}");
                return ExitCode::FAILURE;
            }
        };
        let before = LIVE.load(Ordering::Relaxed);
        PEAK.store(before, Ordering::Relaxed);
        let start = Instant::now();
        let trace = simulate(&PlantParams::default(), controller.as_mut(), black_box(&scenario), h);
        let elapsed = start.elapsed();
        let peak = PEAK.load(Ordering::Relaxed) - before;
        let trace = match trace {
            Ok(t) => t,
            Err(e) => {
                eprintln!("scaling: {e}");
                return ExitCode::FAILURE;
            }
        };
        if run > 0 {
            let x = trace.last().map_or(f64::NAN, |s| s.plant.body_displacement);
            let trace_bytes = trace.len() * size_of::<Sample>();
            println!("run {} ns {} heap_peak {peak} trace_bytes {trace_bytes} x {x:e}", run - 1, elapsed.as_nanos());
        }
    }
    ExitCode::SUCCESS
}
