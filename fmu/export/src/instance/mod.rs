//! The safe core of one FMU instance: the entry guard every call goes through, argument and
//! value checks, variable access. No FFI here; `ffi` converts pointers to slices.
#![allow(
    clippy::result_large_err,
    reason = "a Failure carries its message inline, so a rejected call allocates nothing; it is only moved on error paths"
)]

use std::fmt;

use crate::calls::{Function, Interface, Mode, Standard, State, Status};
use crate::fmu_state::store;
use crate::logging::{Category, Logger, Message};
use crate::model::Model;
use crate::var::{Var, VarType, Variability};

mod access;
mod component;
mod factory;
mod saved_state;
mod step;
#[cfg(test)]
pub(crate) mod tests;
#[cfg(test)]
mod tests_fmi3_types;

pub use component::{Component, Typed, TypedMut};
pub use factory::{Factory, FactoryOf};

/// A failed call: the message to log and whether the instance is left unusable. The message is
/// formatted on the stack ([`Message`]): a rejected call allocates nothing.
#[derive(Debug)]
pub(crate) struct Failure {
    status: Status,
    message: Message,
    poisons: bool,
}

impl Failure {
    /// An argument or sequence error: nothing changed, the importer may correct and retry.
    pub(crate) fn rejected(message: impl fmt::Display) -> Self {
        Self { status: Status::Error, message: Message::of(message), poisons: false }
    }

    /// The model failed: the instance's state is unknown, so only reset or free remain.
    pub(crate) fn model(message: impl fmt::Display) -> Self {
        Self { status: Status::Error, message: Message::of(message), poisons: true }
    }

    pub(crate) fn discard(message: impl fmt::Display) -> Self {
        Self { status: Status::Discard, message: Message::of(message), poisons: false }
    }
}

/// The arguments a call logs under `logCalls`, written only when that category is on.
pub(crate) fn no_args(_: &mut fmt::Formatter<'_>) -> fmt::Result {
    Ok(())
}

/// Shows a call's argument writer as text.
struct Args<F>(F);

impl<F: Fn(&mut fmt::Formatter<'_>) -> fmt::Result> fmt::Display for Args<F> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        (self.0)(f)
    }
}

pub(crate) type Outcome<T = ()> = Result<T, Failure>;

/// One instance of slave `S`.
#[derive(Debug)]
pub struct Instance<S: Model> {
    pub(crate) slave: S,
    /// The state and the interface, with the functions that may take their fast path.
    mode: Mode,
    logger: Logger,
    pub(crate) start_time: f64,
    stop_time: Option<f64>,
    /// Co-Simulation: the next expected communication point (= last successful time).
    /// Model Exchange: the time of the last `fmi2SetTime`.
    pub(crate) time: f64,
    /// Owner of the FMU states this instance made; they are freed with it.
    owner: store::Owner,
    /// The standard whose functions created and call this instance (the names in messages).
    pub(crate) standard: Standard,
    /// Co-Simulation with event mode: the next time event the model announced, which `doStep`
    /// hands to the importer's Event Mode if the step ends on it.
    pub(crate) next_event: Option<f64>,
    /// Co-Simulation with event mode: whether the last step ended on [`Self::next_event`].
    pub(crate) step_ended_at_event: bool,
    /// Scheduled Execution: when the clock last ticked (one activation per instant).
    pub(crate) last_activation: Option<f64>,
    /// The C strings of the last String get: the importer's pointers stay valid until the next.
    pub(crate) strings: Vec<std::ffi::CString>,
    /// The bytes of the last Binary get, likewise.
    pub(crate) binaries: Vec<Vec<u8>>,
}

impl<S: Model> Drop for Instance<S> {
    fn drop(&mut self) {
        store::remove_all_of(self.owner);
    }
}

impl<S: Model> Instance<S> {
    #[cfg(test)]
    pub fn new(logger: Logger) -> Self {
        Self::of(Interface::CoSimulation, logger)
    }

    #[cfg(test)]
    pub fn of(interface: Interface, logger: Logger) -> Self {
        Self::of_standard(Standard::Fmi2, interface, logger)
    }

    pub fn of_standard(standard: Standard, interface: Interface, logger: Logger) -> Self {
        Self {
            standard,
            slave: S::new(),
            mode: Mode::new(State::Instantiated, standard, interface, logger.is_enabled(Category::Calls)),
            logger,
            start_time: 0.0,
            stop_time: None,
            time: 0.0,
            owner: store::new_owner(),
            next_event: None,
            step_ended_at_event: false,
            last_activation: None,
            strings: Vec::new(),
            binaries: Vec::new(),
        }
    }

    pub(crate) fn state(&self) -> State {
        self.mode.state()
    }

    /// What ties this instance to its model description and its FMU states: the GUID (FMI 2.0)
    /// or the instantiation token (FMI 3.0).
    fn identity(&self) -> String {
        factory::token::<S>(self.standard)
    }

    /// The interface the instance was created for (fixed for its life).
    pub(crate) fn interface(&self) -> Interface {
        self.mode.interface()
    }

    pub(crate) fn set_state(&mut self, state: State) {
        self.mode.set_state(state);
    }

    #[cfg(test)]
    pub fn slave(&self) -> &S {
        &self.slave
    }

    /// The one entry guard: checks the calling sequence, logs the call, runs `body`,
    /// and turns a failure into a logged status (and state Error if it poisons). Inlined into
    /// every call, so the checks are a few instructions and the logging stays out of line.
    #[inline(always)]
    pub(crate) fn call<T>(
        &mut self,
        f: Function,
        args: impl Fn(&mut fmt::Formatter<'_>) -> fmt::Result,
        body: impl FnOnce(&mut Self) -> Outcome<T>,
    ) -> Result<T, Status> {
        if self.logger.is_enabled(Category::Calls) {
            self.log_call(f, Args(args));
        }
        let result = if !f.is_of(self.interface()) {
            Err(wrong_interface(self.standard, self.interface(), f.interface()))
        } else if f.is_allowed(self.standard, self.state()) {
            body(self)
        } else {
            Err(illegal_call(self.state()))
        };
        match result {
            Ok(value) => Ok(value),
            Err(failure) => Err(self.fail(f, failure)),
        }
    }

    /// [`Self::call`] of a get or set of the value references `vrs`, logged with their count.
    #[inline(always)]
    pub(crate) fn call_for_vrs<T>(
        &mut self,
        f: Function,
        vrs: &[u32],
        body: impl FnOnce(&mut Self) -> Outcome<T>,
    ) -> Result<T, Status> {
        self.call(f, |w| write!(w, "nvr={}", vrs.len()), body)
    }

    #[inline(never)]
    fn log_call(&self, f: Function, args: impl fmt::Display) {
        let mut message = Message::of(format_args!("{}({args})", f.c_name_in(self.standard)));
        self.logger.log(Status::Ok, Category::Calls, &mut message);
    }

    #[cold]
    #[inline(never)]
    pub(crate) fn fail(&mut self, f: Function, failure: Failure) -> Status {
        self.fail_named(f.c_name_in(self.standard), failure)
    }

    #[cold]
    #[inline(never)]
    fn fail_named(&mut self, name: &str, failure: Failure) -> Status {
        if failure.poisons {
            self.set_state(State::Error);
        }
        let category = if failure.status >= Status::Error { Category::StatusError } else { Category::StatusWarning };
        let mut message = Message::of(format_args!("{name}: {}", failure.message));
        self.logger.log(failure.status, category, &mut message);
        failure.status
    }

    /// The entry guard's checks for a function of a standard's face that the core checks as
    /// `like` (the same interfaces and states) but that the messages call `name`: `fmi3GetInt8`
    /// of a model with no Int8 variable is allowed where `fmi3GetFloat64` is.
    pub(crate) fn admit_as(&mut self, like: Function, name: &str) -> Result<(), Status> {
        let failure = if !like.is_of(self.interface()) {
            wrong_interface(self.standard, self.interface(), like.interface())
        } else if like.is_allowed(self.standard, self.state()) {
            return Ok(());
        } else {
            illegal_call(self.state())
        };
        Err(self.fail_named(name, failure))
    }

    pub(crate) fn status(result: Result<(), Status>) -> Status {
        result.err().unwrap_or(Status::Ok)
    }

    #[inline]
    fn var(&self, vr: u32, expected: VarType) -> Outcome<&'static Var<S>> {
        // Enumerations cross as FMI 2.0's Integers and FMI 3.0's Int64s.
        let as_enumeration = match self.standard {
            Standard::Fmi2 => expected == VarType::Integer,
            Standard::Fmi3 => expected == VarType::Int64,
        };
        match S::VARIABLES.get(vr as usize) {
            // FMI 2.0's description has no arrays and no structural parameters.
            Some(var) if self.standard == Standard::Fmi2 && !var.in_fmi2() => {
                Err(not_in_fmi2(self.reference(vr), var.name(), var.is_array(), var.var_type()))
            }
            Some(var) if var.var_type() == expected => Ok(var),
            Some(var) if var.var_type() == VarType::Enumeration && as_enumeration => Ok(var),
            found => {
                Err(bad_reference(self.standard, self.reference(vr), found.map(|v| (v.name(), v.var_type())), expected))
            }
        }
    }

    /// Whether call `f` can take its fast path: the calling sequence allows it here, nothing is
    /// to be logged and the state is not Error; one bit test ([`Mode`]). A fast path does the
    /// same checks as the full one but reports nothing: anything unusual goes to the full path,
    /// which checks again and says what is wrong.
    #[inline(always)]
    fn is_quiet_and_allowed(&self, f: Function) -> bool {
        self.mode.is_quiet(f)
    }

    /// The event time a saved state carries ([`crate::fmu_state::format::FmiPart::next_event`]):
    /// the next time event, or in Scheduled Execution the last activation.
    pub(crate) fn event_time(&self) -> Option<f64> {
        if self.interface() == Interface::ScheduledExecution { self.last_activation } else { self.next_event }
    }

    /// Restores [`Self::event_time`] from a saved state.
    pub(crate) fn set_event_time(&mut self, time: Option<f64>) {
        (self.next_event, self.last_activation) = match self.interface() {
            Interface::ScheduledExecution => (None, time),
            _ => (time, None),
        };
    }

    /// The value reference this instance's importer uses for the variable at `index` (the
    /// core indexes the model's table; each standard's face translates): what messages name.
    pub(crate) fn reference(&self, index: u32) -> u32 {
        self.standard.value_reference(index, const { crate::var::declares_time(S::VARIABLES) })
    }

    /// The index of the model's clock (FMI 3.0: after `time`'s, which follows the variables'),
    /// or a rejection naming it by value reference.
    pub(crate) fn check_clock(&self, clock: u32) -> Outcome {
        let own = S::VARIABLES.len() as u32 + 1;
        match S::SAMPLE_CLOCK {
            Some(_) if clock == own => Ok(()),
            Some(c) => Err(Failure::rejected(format_args!(
                "value reference {} is not a clock (the clock {} is {})",
                self.reference(clock),
                c.name,
                self.reference(own)
            ))),
            None => Err(Failure::rejected("this model has no clock")),
        }
    }

    #[inline]
    fn check_settable(&self, var: &Var<S>, vr: u32) -> Outcome {
        if var.is_settable_now(self.state()) {
            Ok(())
        } else {
            if var.causality() == crate::Causality::StructuralParameter && var.is_settable() {
                return Err(Failure::rejected(format_args!(
                    "variable {} (vr {}) is a structural parameter: it is set in Configuration Mode \
                     (fmi3EnterConfigurationMode), not in state {:?}",
                    var.name(),
                    self.reference(vr),
                    self.state()
                )));
            }
            Err(not_settable(var.name(), var.is_settable(), var.get_variability(), self.reference(vr), self.state()))
        }
    }
}

#[inline]
fn check_lengths(nvr: usize, nvalues: usize) -> Outcome {
    if nvr == nvalues { Ok(()) } else { Err(length_mismatch(nvr, nvalues)) }
}

// The error paths are out of line, so that the checks on every call stay a few instructions.

#[cold]
#[inline(never)]
fn length_mismatch(nvr: usize, nvalues: usize) -> Failure {
    Failure::rejected(format_args!("{nvr} value references but {nvalues} values"))
}

#[cold]
#[inline(never)]
fn not_settable(name: &str, settable: bool, variability: Variability, vr: u32, state: State) -> Failure {
    if settable {
        let variability = variability.as_str();
        Failure::rejected(format_args!(
            "variable {name} (vr {vr}) is {variability} and cannot be set in state {state:?}"
        ))
    } else {
        Failure::rejected(format_args!("variable {name} (vr {vr}) cannot be set"))
    }
}

#[cold]
#[inline(never)]
fn wrong_interface(standard: Standard, this: Interface, home: Option<Interface>) -> Failure {
    let this = this.c_name_in(standard);
    match home {
        Some(home) => {
            let home = home.c_name_in(standard);
            Failure::rejected(format_args!(
                "not a function of this instance's interface ({this}; it belongs to {home})"
            ))
        }
        None => Failure::rejected(format_args!("not a function of this instance's interface ({this})")),
    }
}

#[cold]
#[inline(never)]
fn illegal_call(state: State) -> Failure {
    Failure::rejected(format_args!("Illegal call sequence (state {state:?})."))
}

/// A value that overflowed: never handed out as if it were a result.
#[cold]
#[inline(never)]
fn overflowed(name: &str, vr: u32, value: fmt::Arguments<'_>) -> Failure {
    Failure::rejected(format_args!(
        "variable {name} (vr {vr}) evaluates to {value}: the inputs or parameters are beyond what the model can represent"
    ))
}

#[cold]
#[inline(never)]
fn not_in_fmi2(vr: u32, name: &str, array: bool, of: VarType) -> Failure {
    let what = if array { "an FMI 3.0 array" } else { "FMI 3.0's alone" };
    Failure::rejected(format_args!(
        "value reference {vr} does not exist in FMI 2.0 (it is {name}, {what} of {})",
        of.fmi3_name()
    ))
}

/// The counts of a get or set of arrays: `nValues` against the elements of the variables named.
#[cold]
#[inline(never)]
fn count_mismatch(nvalues: usize, elements: usize) -> Failure {
    Failure::rejected(format_args!(
        "nValues = {nvalues}, but the variables of the value references have {elements} values (an array \
         counts its elements)"
    ))
}

#[cold]
#[inline(never)]
fn bad_reference(standard: Standard, vr: u32, found: Option<(&str, VarType)>, expected: VarType) -> Failure {
    match found {
        None => Failure::rejected(format_args!("value reference {vr} does not exist")),
        // A variable of one of FMI 3.0's own types is not in the FMI 2.0 description.
        Some((name, actual)) if standard == Standard::Fmi2 && !actual.in_fmi2() => Failure::rejected(format_args!(
            "value reference {vr} does not exist in FMI 2.0 (it is {name}, an FMI 3.0 {})",
            actual.fmi3_name()
        )),
        Some((name, actual)) => {
            let (actual, expected) = match standard {
                Standard::Fmi2 => (actual.as_str(), expected.as_str()),
                Standard::Fmi3 => (actual.fmi3_name(), expected.fmi3_name()),
            };
            Failure::rejected(format_args!("variable {name} (vr {vr}) is {actual}, not {expected}"))
        }
    }
}

/// Whether the master's time `a` matches ours, `b`. Masters accumulate `t += h`, which drifts
/// by a few ulps of the time and of the step, so the tolerance is relative to our own time and
/// to the step, the step counted at most as 1 s (a huge step must not excuse a wrong time).
/// For a finite `b` (our time, a stopTime that is passed) an infinite or NaN `a` is never close,
/// as `|a - b|` is then infinite or NaN; so `a` needs no finiteness check of its own.
#[inline]
fn is_close(a: f64, b: f64, h: f64) -> bool {
    (a - b).abs() <= 1e-9 * b.abs().max(h.min(1.0))
}
