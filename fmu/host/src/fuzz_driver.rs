//! The fuzz driver both standards' fuzzers run under: one thread per FMU, each reporting what
//! it is doing ([`Progress`]), watched by the calling thread so that a call that does not
//! return is reported with the calls leading to it ([`run_watched`]); an FMU's random stream
//! (`stream_of`) and the kind of a failure, for counting them (`kind_of`).

use std::collections::BTreeMap;
use std::sync::Arc;
use std::time::{Duration, Instant};

use crate::recorder::Status;
use crate::rng::Rng;

/// Settings of one run (both fuzzers).
#[derive(Debug, Clone, Copy)]
pub struct Config {
    /// Sequences per FMU.
    pub sequences: usize,
    pub seed: u64,
    /// Most calls in one sequence (besides instantiating and freeing).
    pub max_calls: usize,
    /// A call running longer than this is a hang.
    pub call_timeout: std::time::Duration,
}

/// What happened on one FMU (both standards; `by_state` is FMI 2.0's only).
#[derive(Debug, Clone, Default)]
pub struct Stats {
    pub fmu: String,
    pub sequences: usize,
    pub instances: usize,
    /// FMI calls made, probes, instantiate and free included.
    pub calls: u64,
    /// Of which probes of the host's own (to learn a state).
    pub probe_calls: u64,
    /// Calls per function name and status.
    pub histogram: BTreeMap<String, BTreeMap<String, u64>>,
    /// Generated calls per state the host knew the instance to be in.
    pub by_state: BTreeMap<String, u64>,
    /// Corrupted serialized states that were accepted (none expected).
    pub mutated_accepted: u64,
    pub mutated_rejected: u64,
    /// FNV-1a over every (function, status) in order: equal for equal runs.
    pub digest: u64,
    pub failures: u64,
    /// Failures by kind (the message with its numbers and arguments blanked).
    pub failure_kinds: BTreeMap<String, u64>,
    pub seconds: f64,
}

impl Stats {
    /// Nothing yet on the FMU named `fmu`; the digest starts at FNV-1a's offset basis.
    pub(crate) fn new(fmu: String) -> Self {
        Self { fmu, digest: 0xcbf2_9ce4_8422_2325, ..Self::default() }
    }

    /// One call of function `name` and what it returned: counted and digested.
    pub(crate) fn count(&mut self, name: &str, status: Status) {
        self.calls += 1;
        *self.histogram.entry(name.to_owned()).or_default().entry(status.to_string()).or_default() += 1;
        for b in name.bytes().chain(status.to_c().to_le_bytes()) {
            self.digest = (self.digest ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
}

/// The line of the fuzzers' reports on one FMU.
impl std::fmt::Display for Stats {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}: {} sequences, {} instances, {} calls ({} of them probes), {:.1} s, digest {:016x}, corrupted states accepted {} / rejected {}, failures {}",
            self.fmu,
            self.sequences,
            self.instances,
            self.calls,
            self.probe_calls,
            self.seconds,
            self.digest,
            self.mutated_accepted,
            self.mutated_rejected,
            self.failures
        )
    }
}

/// What a fuzzing thread is doing, readable by the watchdog: the calls of the current
/// sequence so far and when the current call began.
#[derive(Debug, Default)]
pub struct Progress {
    pub(crate) history: std::sync::Mutex<Vec<String>>,
    /// Milliseconds since [`epoch`] + 1 at which the current call began; 0 between calls.
    call_started: std::sync::atomic::AtomicU64,
    pub(crate) current: std::sync::Mutex<String>,
    pub(crate) sequences_done: std::sync::atomic::AtomicU64,
    pub(crate) calls: std::sync::atomic::AtomicU64,
}

pub(crate) fn epoch() -> Instant {
    static EPOCH: std::sync::OnceLock<Instant> = std::sync::OnceLock::new();
    *EPOCH.get_or_init(Instant::now)
}

impl Progress {
    pub(crate) fn lock(&self) -> std::sync::MutexGuard<'_, Vec<String>> {
        self.history.lock().unwrap_or_else(|p| p.into_inner())
    }

    pub(crate) fn begin(&self, what: &str) {
        *self.current.lock().unwrap_or_else(|p| p.into_inner()) = what.to_owned();
        let now = epoch().elapsed().as_millis() as u64 + 1;
        self.call_started.store(now, std::sync::atomic::Ordering::SeqCst);
    }

    pub(crate) fn end(&self) {
        self.call_started.store(0, std::sync::atomic::Ordering::SeqCst);
    }

    /// How long the current call has been running.
    pub(crate) fn running_for(&self) -> Option<std::time::Duration> {
        let started = self.call_started.load(std::sync::atomic::Ordering::SeqCst);
        (started != 0).then(|| {
            let now = epoch().elapsed().as_millis() as u64 + 1;
            std::time::Duration::from_millis(now.saturating_sub(started))
        })
    }
}

/// A call that has not returned in time: what the thread was calling and had called.
#[derive(Debug, Clone)]
pub struct Hang {
    /// The call that does not return.
    pub current: String,
    /// The calls of its sequence before it.
    pub history: Vec<String>,
    /// Sequences complete before the hung one.
    pub sequences_done: u64,
    /// Calls made before the hung one.
    pub calls: u64,
}

/// Runs `work` on every FMU with `config`, one thread each, and watches them: a call that runs
/// longer than `config.call_timeout` is handed to `on_hang` with the index of its FMU, and its thread is left running
/// (it cannot be stopped, so the caller must exit the process when this returns). Returns each
/// FMU's outcome, in the order of `fmus`, `None` for a hung one.
pub fn run_watched<F, O>(
    fmus: &[Arc<F>],
    config: &Config,
    work: fn(&F, &Config, &Progress) -> O,
    mut on_hang: impl FnMut(usize, Hang),
) -> Vec<Option<O>>
where
    F: Send + Sync + 'static,
    O: Send + 'static,
{
    let _ = epoch();
    let (config, timeout) = (*config, config.call_timeout);
    // A hung thread outlives this function, so it shares what it uses.
    let progress: Vec<Arc<Progress>> = fmus.iter().map(|_| Arc::new(Progress::default())).collect();
    let mut threads: Vec<Option<std::thread::JoinHandle<O>>> = fmus
        .iter()
        .zip(&progress)
        .map(|(fmu, p)| {
            let (fmu, p) = (Arc::clone(fmu), Arc::clone(p));
            Some(std::thread::spawn(move || work(&fmu, &config, &p)))
        })
        .collect();
    let mut results: Vec<Option<O>> = (0..fmus.len()).map(|_| None).collect();
    while threads.iter().any(Option::is_some) {
        std::thread::sleep(Duration::from_millis(20));
        for (k, slot) in threads.iter_mut().enumerate() {
            let Some(thread) = slot else { continue };
            if thread.is_finished() {
                results[k] = slot.take().map(|t| t.join().expect("a fuzzing thread panicked"));
            } else if progress[k].running_for().is_some_and(|d| d > timeout) {
                let p = &progress[k];
                on_hang(k, Hang {
                    current: p.current.lock().unwrap_or_else(|e| e.into_inner()).clone(),
                    history: p.lock().clone(),
                    sequences_done: p.sequences_done.load(std::sync::atomic::Ordering::Relaxed),
                    calls: p.calls.load(std::sync::atomic::Ordering::Relaxed),
                });
                *slot = None; // left running; the process exits after the report
            }
        }
    }
    results
}

/// Runs `config.sequences` sequences of `fuzzer` (`sequence` runs the one numbered), counting
/// them and their time in its `stats` and telling `progress` after each.
pub(crate) fn run_sequences<F>(
    config: &Config,
    progress: &Progress,
    fuzzer: &mut F,
    sequence: fn(&mut F, usize),
    stats: fn(&mut F) -> &mut Stats,
) {
    let started = Instant::now();
    for s in 0..config.sequences {
        sequence(fuzzer, s);
        let stats = stats(fuzzer);
        stats.sequences += 1;
        progress.sequences_done.store(s as u64 + 1, std::sync::atomic::Ordering::Relaxed);
        progress.calls.store(stats.calls, std::sync::atomic::Ordering::Relaxed);
    }
    stats(fuzzer).seconds = started.elapsed().as_secs_f64();
}

/// The calls of a sequence on its instances `all` (at least one): 1 to `max_calls` of them,
/// each by `step` on an instance drawn from the fuzzer's `rng`.
pub(crate) fn random_calls<F, T>(
    max_calls: usize,
    fuzzer: &mut F,
    all: &mut [T],
    rng: fn(&mut F) -> &mut Rng,
    step: fn(&mut F, &mut [T], usize),
) {
    let calls = rng(fuzzer).between(1, max_calls);
    for _ in 0..calls {
        let k = rng(fuzzer).below(all.len());
        step(fuzzer, all, k);
    }
}

/// The random stream of an FMU: from its model name, so that what an FMU gets does not depend
/// on which other FMUs are fuzzed with it or in which order.
pub(crate) fn stream_of(model_name: &str) -> u64 {
    model_name.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3))
}

/// A failure message with what varies between occurrences (numbers, argument lists, names of
/// instances) blanked, to count failures by kind.
pub(crate) fn kind_of(message: &str) -> String {
    let mut out = String::new();
    let mut depth = 0;
    for c in message.chars() {
        match c {
            '(' | '[' => {
                if depth == 0 {
                    out.push(c);
                    out.push('…');
                }
                depth += 1;
            }
            ')' | ']' => {
                depth -= 1;
                if depth == 0 {
                    out.push(c);
                }
            }
            _ if depth > 0 => {}
            '0'..='9' | '.' | '-' | '+' | 'e' if out.ends_with('#') || out.ends_with(' ') || out.ends_with('=') => {
                if !out.ends_with('#') {
                    out.push('#');
                }
            }
            _ => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failure_kinds_blank_what_varies() {
        let a = kind_of(
            "fmi2DoStep(inf, 1e-3, false): returned fmi2OK although communication point 1.5 does not continue 0.25",
        );
        let b =
            kind_of("fmi2DoStep(0, 7, true): returned fmi2OK although communication point -3e10 does not continue 2");
        assert_eq!(a, b);
        assert_eq!(a, "fmi2DoStep(…): returned fmi2OK although communication point # does not continue #");
        assert_ne!(kind_of("x (vr 3) = NaN read"), kind_of("x (vr 3) = inf read"));
    }

    #[test]
    fn streams_follow_the_model_name() {
        assert_eq!(stream_of("A"), stream_of("A"));
        assert_ne!(stream_of("A"), stream_of("B"));
    }
}
