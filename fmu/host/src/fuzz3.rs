//! `fmi-host fuzz3`: random FMI 3.0 call sequences per declared interface, each call checked
//! against [`crate::standard3`]'s table, under the same hang watchdog as `fuzz` (one thread
//! per FMU, [`crate::fuzz_driver::Progress`] polled by the main thread).
//!
//! The host keeps its model of each instance (its state per the standard, the time reached)
//! and of the FMU states it was handed (live or freed, the state each holds). Checks on every
//! call: the status is fmi3OK, fmi3Warning or fmi3Error (never fmi3Discard, which these FMUs
//! never return, fmi3Fatal or a non-status); every fmi3Error came with an error message; a call
//! the table forbids in the state is rejected with "Illegal call sequence" (any message for a
//! function of another interface or one the model description does not offer) and leaves the
//! state unchanged (checked by the probes); an allowed call with valid arguments succeeds and
//! reaches the standard's next state; a call with arguments the host knows to be invalid (NULL
//! arrays with n > 0, unknown value references, NaN inputs, a non-positive step, a mutated
//! serialized state) does not return fmi3OK and changes nothing.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::sync::Arc;
use std::time::Instant;

use crate::drive3::{ok, probe, start_time};
use crate::recorder::Status;
use crate::fmu3::{Fmu3, Instance3};
use crate::fuzz_driver::{Config, Progress, Stats, kind_of, random_calls, run_sequences, run_watched, stream_of};
use crate::matrix3;
use crate::md3::{Causality, VarType};
use crate::mutate;
use crate::rng::Rng;
use crate::standard3::{Allowed, Capability, Function3, State3};

/// One instance as the host models it.
struct Tracked<'a> {
    inst: Instance3<'a>,
    state: Option<State3>,
    time: f64,
    /// A step or integrator step asked for event handling that was not done yet.
    event_pending: bool,
}

/// An FMU state handed out: the owner's index, the handle, the state it holds, and whether
/// it is still live.
struct Handle {
    owner: usize,
    value: usize,
    state: State3,
    time: f64,
    live: bool,
}

struct Fuzzer3<'a> {
    fmu: &'a Fmu3,
    rng: Rng,
    stats: Stats,
    failures: Vec<String>,
    progress: &'a Progress,
    h: f64,
    max_calls: usize,
    handles: Vec<Handle>,
    /// Serialized states by the interface of the instance they came from (a state restores
    /// only into an instance of the same interface).
    blobs: BTreeMap<crate::standard3::Interface, Vec<Vec<u8>>>,
    sequence: usize,
}

/// An argument variant of a generated call.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Variant {
    Valid,
    NullArray,
    UnknownVr,
    NaN,
    BadStep,
}

impl<'a> Fuzzer3<'a> {
    fn fail(&mut self, what: String) {
        self.stats.failures += 1;
        *self.stats.failure_kinds.entry(kind_of(&what)).or_default() += 1;
        if self.failures.len() < 200 {
            let history = self.progress.lock().clone();
            self.failures.push(format!(
                "{} sequence {}: {what}\n    after: {}",
                self.fmu.file_name(),
                self.sequence,
                history.join("; ")
            ));
        }
    }

    fn count(&mut self, name: &str, status: Status) {
        self.stats.count(name, status);
    }

    fn note(&self, line: String) {
        self.progress.lock().push(line);
    }

    /// Learns the state with the three probes that change nothing.
    fn learn(&mut self, t: &mut Tracked<'_>) {
        let reachable = t.inst.interface.reachable(&self.fmu.md);
        let p = probe(&t.inst, &reachable, false);
        self.stats.probe_calls += 3;
        self.stats.calls += 3;
        t.state = p.state;
    }

    /// Makes one generated call on `all[k]` and checks it.
    fn step(&mut self, all: &mut [Tracked<'a>], k: usize) {
        if all[k].state.is_none() {
            self.learn(&mut all[k]);
        }
        let interface = all[k].inst.interface;
        let md = &self.fmu.md;
        let Some(state) = all[k].state else {
            // A pair the probes cannot split without changing the state: fmi3Reset.
            let s = all[k].inst.plain(crate::fmu3::Plain::Reset);
            self.count("fmi3Reset", s);
            all[k].state = ok(s).then_some(State3::Instantiated);
            all[k].time = start_time(md);
            return;
        };
        let functions = Function3::all();
        let allowed: Vec<Function3> =
            functions.iter().copied().filter(|f| f.allowed_for(md, interface, state) == Allowed::Yes).collect();
        let f = if !allowed.is_empty() && self.rng.chance(0.5) {
            *self.rng.pick(&allowed)
        } else {
            *self.rng.pick(&functions)
        };
        let variant = if self.rng.chance(0.8) {
            Variant::Valid
        } else {
            *self.rng.pick(&[Variant::NullArray, Variant::UnknownVr, Variant::NaN, Variant::BadStep])
        };
        let (t_now, h) = (all[k].time, self.h);
        let description = format!("#{k} {f} {variant:?} in {state} at t = {t_now}");
        self.note(description.clone());
        self.progress.begin(&description);
        let mark = all[k].inst.recorder().len();
        let (status, invalid, restored) = self.execute(&all[k], k, f, variant, state);
        self.progress.end();
        let Some(status) = status else { return };
        self.count(&f.c_name(), status);
        let messages = all[k].inst.recorder().since(mark);
        let errors: Vec<_> = messages.iter().filter(|m| m.status == Status::Error).collect();
        let illegal = errors.iter().any(|m| m.text.contains("Illegal call sequence"));
        if !matches!(status, Status::Ok | Status::Warning | Status::Error) {
            self.fail(format!("{description}: returned {status}"));
        }
        if status == Status::Error && errors.is_empty() {
            self.fail(format!("{description}: fmi3Error without an error message"));
        }
        let capability = f.capability().filter(|c| !matches!(c, Capability::VariablesOf(_)));
        let unsupported = capability.is_some_and(|c| !c.holds(md, interface.kind()));
        let belongs = f.belongs_to(interface);
        let certain = interface.states().iter().any(|&s| f.allowed(interface, s) == Allowed::Yes);
        let expected = if belongs { f.allowed_for(&self.fmu.md, interface, state) } else { Allowed::No };
        let t = &mut all[k];
        match expected {
            Allowed::No => {
                if status != Status::Error {
                    self.fail(format!("{description}: not allowed, returned {status}"));
                } else if belongs && !unsupported && certain && !illegal {
                    self.fail(format!("{description}: rejected without \"Illegal call sequence\""));
                }
                self.check_unchanged(t, state, &description);
            }
            Allowed::Yes | Allowed::Open(_) => {
                let lenient = matches!(expected, Allowed::Open(_)) || unsupported || t.event_pending;
                if ok(status) {
                    if invalid.is_some() {
                        self.fail(format!("{description}: {} accepted", invalid.unwrap_or_default()));
                    }
                    t.state = match (f, restored) {
                        // Whether a restore also restores the mode the state was saved in is
                        // the FMU's: the host asks.
                        (Function3::SetFmuState, Some((_, time))) => {
                            t.time = time;
                            None
                        }
                        _ => Some(f.next_state(interface, state)),
                    };
                    self.advance_time(t, f, t_now, h);
                } else if invalid.is_some() || lenient {
                    self.check_unchanged(t, state, &description);
                } else if f.may_fail_in_model() {
                    // A model error takes the FMU to Terminated (§2.3.1); the host asks.
                    t.state = None;
                } else {
                    let first = errors.first().map(|m| m.text.clone()).unwrap_or_default();
                    self.fail(format!("{description}: allowed with valid arguments, returned {status}: \"{first}\""));
                    t.state = None;
                }
            }
        }
    }

    fn advance_time(&self, t: &mut Tracked<'_>, f: Function3, t_now: f64, h: f64) {
        match f {
            Function3::DoStep | Function3::SetTime | Function3::ActivateModelPartition => t.time = t_now + h,
            Function3::Reset => {
                t.time = start_time(&self.fmu.md);
                t.event_pending = false;
            }
            Function3::EnterEventMode => t.event_pending = false,
            _ => {}
        }
    }

    /// After a rejection: the state must be as before (probed one time in four).
    fn check_unchanged(&mut self, t: &mut Tracked<'_>, before: State3, description: &str) {
        if self.rng.chance(0.25) {
            self.learn(t);
            if t.state.is_some_and(|s| s != before) {
                let now = t.state;
                self.fail(format!("{description}: rejected, but the state changed from {before} to {now:?}"));
            }
            if t.state.is_none() {
                t.state = Some(before);
            }
        } else {
            t.state = Some(before);
        }
    }

    /// Makes the call; returns its status (None: not made), why the host knows the arguments
    /// to be invalid, and for a restore the state and time restored.
    #[allow(clippy::type_complexity)]
    fn execute(
        &mut self,
        t: &Tracked<'_>,
        k: usize,
        f: Function3,
        variant: Variant,
        state: State3,
    ) -> (Option<Status>, Option<String>, Option<(State3, f64)>) {
        use Function3::*;
        let i = &t.inst;
        let md = &self.fmu.md;
        let unknown = md.max_value_reference() + 1 + self.rng.below(1000) as u32;
        let input = md.variables.iter().find(|v| v.causality == Causality::Input && v.var_type == VarType::Float64);
        match (f, variant) {
            (Get(VarType::Float64), Variant::NullArray) => {
                return (Some(i.get(VarType::Float64, None, 1, 1, false).0), Some("NULL vr with n = 1".into()), None);
            }
            (Get(VarType::Float64), Variant::UnknownVr) => {
                let s = i.get(VarType::Float64, Some(&[unknown]), 1, 1, false).0;
                return (Some(s), Some(format!("unknown vr {unknown}")), None);
            }
            (Set(VarType::Float64), Variant::NullArray) => {
                return (
                    Some(i.set(VarType::Float64, Some(&[0]), 1, None, 1)),
                    Some("NULL values with n = 1".into()),
                    None,
                );
            }
            (Set(VarType::Float64), Variant::UnknownVr) => {
                let s = i.set(VarType::Float64, Some(&[unknown]), 1, Some(&[1.0]), 1);
                return (Some(s), Some(format!("unknown vr {unknown}")), None);
            }
            (Set(VarType::Float64), Variant::NaN) if input.is_some() => {
                let vr = input.map_or(0, |v| v.value_reference);
                return (
                    Some(i.set(VarType::Float64, Some(&[vr]), 1, Some(&[f64::NAN]), 1)),
                    Some("NaN input".into()),
                    None,
                );
            }
            (DoStep, Variant::BadStep) => {
                let h = *self.rng.pick(&[0.0, -self.h, f64::NAN, f64::INFINITY]);
                return (Some(i.do_step(t.time, h, false, None)), Some(format!("step size {h}")), None);
            }
            (SetTime, Variant::NaN) => return (Some(i.set_time(f64::NAN)), Some("time NaN".into()), None),
            _ => {}
        }
        match f {
            GetFmuState => {
                let mut value = 0usize;
                let s = i.get_fmu_state(Some(&mut value));
                if ok(s) && value != 0 {
                    self.add_handle(Handle { owner: k, value, state, time: t.time, live: true });
                }
                (Some(s), None, None)
            }
            SetFmuState | FreeFmuState | SerializedFmuStateSize | SerializeFmuState => {
                let mine: Vec<usize> = (0..self.handles.len()).filter(|&h| self.handles[h].owner == k).collect();
                if mine.is_empty() {
                    return (None, None, None);
                }
                let h = *self.rng.pick(&mine);
                let (value, live, saved) =
                    (self.handles[h].value, self.handles[h].live, (self.handles[h].state, self.handles[h].time));
                let invalid = (!live).then(|| "a freed FMU state".to_owned());
                if !live && self.rng.chance(0.7) {
                    return (None, None, None);
                }
                let s = match f {
                    SetFmuState => i.set_fmu_state(value),
                    FreeFmuState => {
                        let mut v = value;
                        let s = i.free_fmu_state(Some(&mut v));
                        if ok(s) {
                            self.handles[h].live = false;
                        }
                        s
                    }
                    SerializedFmuStateSize => i.serialized_fmu_state_size(value, Some(&mut 0)),
                    _ => {
                        let mut size = 0;
                        let s1 = i.serialized_fmu_state_size(value, Some(&mut size));
                        self.count("fmi3SerializedFMUStateSize", s1);
                        let mut blob = vec![0u8; size];
                        let s = i.serialize_fmu_state(value, size, Some(&mut blob));
                        let pool = self.blobs.entry(i.interface).or_default();
                        if ok(s) && size > 0 && pool.len() < 64 {
                            pool.push(blob);
                        }
                        s
                    }
                };
                (Some(s), invalid, (f == SetFmuState).then_some(saved))
            }
            DeserializeFmuState => {
                let Some(pool) = self.blobs.get(&i.interface).filter(|p| !p.is_empty()) else {
                    return (None, None, None);
                };
                let blob = self.rng.pick(pool).clone();
                let mutated = self.rng.chance(0.5);
                let bytes = if mutated { mutate::apply(&blob, &mutate::random(&mut self.rng, &blob)) } else { blob };
                let mut value = 0usize;
                let s = i.deserialize_fmu_state(Some(&bytes), bytes.len(), Some(&mut value));
                if mutated {
                    if ok(s) {
                        self.stats.mutated_accepted += 1;
                    } else {
                        self.stats.mutated_rejected += 1;
                    }
                }
                if ok(s) && value != 0 {
                    // The state a blob holds is not known to the host: it is not restored.
                    self.add_handle(Handle { owner: k, value, state: State3::Error, time: t.time, live: true });
                }
                (Some(s), mutated.then(|| "a mutated serialized state".to_owned()), None)
            }
            _ => {
                let mut mark = 0;
                match matrix3::call(i, state, f, t.time, self.h, &mut mark) {
                    Ok(s) => (Some(s), None, None),
                    Err(_) => (None, None, None),
                }
            }
        }
    }

    /// Records a handle handed out; a freed handle with the same value (the allocator reused
    /// the address) is forgotten, since the FMU cannot tell them apart.
    fn add_handle(&mut self, h: Handle) {
        self.handles.retain(|old| old.value != h.value);
        self.handles.push(h);
    }

    fn sequence(&mut self, sequence: usize) {
        self.sequence = sequence;
        self.progress.lock().clear();
        let interfaces = self.fmu.interfaces();
        let interface = *self.rng.pick(&interfaces);
        let n = self.rng.between(1, 2);
        let mut all: Vec<Tracked<'a>> = Vec::new();
        for j in 0..n {
            self.progress.begin("instantiate");
            let inst = self.fmu.instantiate(interface, &format!("fuzz{j}"));
            self.progress.end();
            match inst {
                Ok(inst) => {
                    self.count("fmi3Instantiate", Status::Ok);
                    self.stats.instances += 1;
                    all.push(Tracked {
                        inst,
                        state: Some(State3::Instantiated),
                        time: start_time(&self.fmu.md),
                        event_pending: false,
                    });
                }
                Err(e) => self.fail(format!("{interface}: {e}")),
            }
        }
        if all.is_empty() {
            return;
        }
        random_calls(self.max_calls, self, &mut all, |f| &mut f.rng, Self::step);
        // Free FMU states still live, then the instances in random order.
        for h in std::mem::take(&mut self.handles) {
            if h.live {
                let mut v = h.value;
                let s = all[h.owner].inst.free_fmu_state(Some(&mut v));
                self.count("fmi3FreeFMUState", s);
            }
        }
        while !all.is_empty() {
            let t = all.swap_remove(self.rng.below(all.len()));
            self.progress.begin("fmi3FreeInstance");
            let errors: Vec<_> = t.inst.free_logged().into_iter().filter(|m| m.status == Status::Error).collect();
            self.progress.end();
            self.count("fmi3FreeInstance", Status::Ok);
            if let Some(e) = errors.first() {
                self.fail(format!("fmi3FreeInstance logged an error: {}", e.text));
            }
        }
    }
}

/// What fuzzing one FMU found: its statistics and the first failures in full.
pub type Outcome3 = (Stats, Vec<String>);

/// Fuzzes one FMU.
pub fn fuzz_fmu(fmu: &Fmu3, config: &Config, progress: &Progress) -> Outcome3 {
    let mut f = Fuzzer3 {
        fmu,
        rng: Rng::stream(config.seed, stream_of(&fmu.md.model_name)),
        stats: Stats::new(fmu.file_name()),
        failures: Vec::new(),
        progress,
        h: fmu.md.step_size(),
        max_calls: config.max_calls.max(1),
        handles: Vec::new(),
        blobs: BTreeMap::new(),
        sequence: 0,
    };
    run_sequences(config, progress, &mut f, Fuzzer3::sequence, |f| &mut f.stats);
    (f.stats, f.failures)
}

/// Fuzzes every FMU, one thread each, under the watchdog; returns the report and whether every
/// check held.
pub fn run(fmus: Vec<Fmu3>, config: &Config) -> (String, bool) {
    let started = Instant::now();
    let fmus: Vec<Arc<Fmu3>> = fmus.into_iter().map(Arc::new).collect();
    let mut hung = Vec::new();
    let results = run_watched(&fmus, config, fuzz_fmu, |k, hang| {
            let report = format!(
                "HANG {}: a call has not returned after {} s: {}\n  the calls of its sequence: {}",
                fmus[k].file_name(),
                config.call_timeout.as_secs_f64(),
                hang.current,
                hang.history.join("; ")
            );
            eprintln!("{report}");
            hung.push(report);
        },
    );
    let mut results: Vec<Outcome3> = results.into_iter().flatten().collect();
    for fmu in &fmus {
        fmu.remove_files();
    }
    let mut text = String::new();
    let _ = writeln!(
        text,
        "fmi-host fuzz3: seed {}, {} sequences per FMU, up to {} calls each",
        config.seed, config.sequences, config.max_calls
    );
    let mut ok_all = hung.is_empty();
    let (mut calls, mut sequences, mut instances) = (0, 0, 0);
    let mut kinds: BTreeMap<String, u64> = BTreeMap::new();
    results.sort_by(|a, b| a.0.fmu.cmp(&b.0.fmu));
    for (s, failures) in &results {
        let _ = writeln!(text, "{s}");
        calls += s.calls;
        sequences += s.sequences;
        instances += s.instances;
        ok_all &= s.failures == 0 && failures.is_empty();
        for (k, n) in &s.failure_kinds {
            *kinds.entry(format!("{}: {k}", s.fmu)).or_default() += n;
        }
    }
    let _ = writeln!(
        text,
        "total: {sequences} sequences, {instances} instances, {calls} calls, {:.1} s wall",
        started.elapsed().as_secs_f64()
    );
    if !kinds.is_empty() {
        let _ = writeln!(text, "failures by kind:");
        let mut v: Vec<_> = kinds.into_iter().collect();
        v.sort_by_key(|k| std::cmp::Reverse(k.1));
        let all = std::env::var_os("FMI_HOST_ALL_KINDS").is_some();
        for (k, n) in v.iter().take(if all { usize::MAX } else { 40 }) {
            let _ = writeln!(text, "  {n:>7}  {k}");
        }
        let _ = writeln!(text, "first failures:");
        for (_, failures) in &results {
            for f in failures.iter().take(5) {
                let _ = writeln!(text, "  {f}");
            }
        }
    }
    for h in &hung {
        let _ = writeln!(text, "{h}");
    }
    let _ = writeln!(text, "{}", if ok_all { "every check held" } else { "FAILED" });
    (text, ok_all)
}
