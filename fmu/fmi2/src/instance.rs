//! The safe core of one FMU instance: the entry guard every call goes through, argument and
//! value checks, variable access. No FFI here; `ffi` converts pointers to slices.
#![allow(
    clippy::result_large_err,
    reason = "a Failure carries its message inline, so a rejected call allocates nothing; it is only moved on error paths"
)]

use std::fmt;

use crate::calls::{Function, Interface, Mode, Standard, State, Status, StatusKind};
use crate::fmu_state::format::{self, FmiPart, StateWriter};
use crate::fmu_state::{StateFields, store};
use crate::logging::{Category, Logger, Message};
use crate::slave::{Slave, guid, instantiation_token};
use crate::var::{CBool, Scalar, Var, VarType, Variability};

/// Why `fmi2DoStep`'s arguments are refused.
enum StepArguments {
    /// The step is not finite and > 0, or ends at an infinite time.
    Invalid,
    /// The communication point is not where the last step ended.
    NotTheLastPoint,
    /// The step would pass this stopTime.
    PastStop(f64),
}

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

    fn discard(message: impl fmt::Display) -> Self {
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
pub struct Instance<S: Slave> {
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
    standard: Standard,
}

impl<S: Slave> Drop for Instance<S> {
    fn drop(&mut self) {
        store::remove_all_of(self.owner);
    }
}

impl<S: Slave> Instance<S> {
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
            mode: Mode::new(State::Instantiated, interface, logger.is_enabled(Category::Calls)),
            logger,
            start_time: 0.0,
            stop_time: None,
            time: 0.0,
            owner: store::new_owner(),
        }
    }

    pub(crate) fn state(&self) -> State {
        self.mode.state()
    }

    /// What ties this instance to its model description and its FMU states: the GUID (FMI 2.0)
    /// or the instantiation token (FMI 3.0).
    fn identity(&self) -> String {
        token::<S>(self.standard)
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
        let result = match f.interface() {
            Some(interface) if interface != self.interface() => {
                Err(wrong_interface(self.standard, self.interface(), interface))
            }
            _ if f.is_allowed_in(self.state()) => body(self),
            _ => Err(illegal_call(self.state())),
        };
        match result {
            Ok(value) => Ok(value),
            Err(failure) => Err(self.fail(f, failure)),
        }
    }

    #[inline(never)]
    fn log_call(&self, f: Function, args: impl fmt::Display) {
        let mut message = Message::of(format_args!("{}({args})", f.c_name_in(self.standard)));
        self.logger.log(Status::Ok, Category::Calls, &mut message);
    }

    #[cold]
    #[inline(never)]
    fn fail(&mut self, f: Function, failure: Failure) -> Status {
        if failure.poisons {
            self.set_state(State::Error);
        }
        let category = if failure.status >= Status::Error { Category::StatusError } else { Category::StatusWarning };
        let mut message = Message::of(format_args!("{}: {}", f.c_name_in(self.standard), failure.message));
        self.logger.log(failure.status, category, &mut message);
        failure.status
    }

    pub(crate) fn status(result: Result<(), Status>) -> Status {
        result.err().unwrap_or(Status::Ok)
    }

    #[inline]
    fn var(&self, vr: u32, expected: VarType) -> Outcome<&'static Var<S>> {
        match S::VARIABLES.get(vr as usize) {
            Some(var) if var.var_type() == expected => Ok(var),
            found => Err(bad_reference(vr, found.map(|v| (v.name(), v.var_type())), expected)),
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

    /// The common case of a get in a few instructions per value; the rest: [`Self::get_checked`].
    #[inline(always)]
    fn get<T: Scalar + fmt::Debug>(&mut self, f: Function, vrs: &[u32], out: &mut [T]) -> Status {
        // One value, as a C master mostly asks, apart: then nothing but the slot stays live
        // across the getter's call, so the call saves one register, not six.
        if let ([vr], [slot]) = (vrs, &mut *out) {
            if let Some(value) = self.read_quietly(f, *vr) {
                *slot = value;
                return Status::Ok;
            }
        }
        self.get_many(f, vrs, out)
    }

    /// The fast path of a one-value get `f` of `vr`: its value if the call is quiet and allowed
    /// and `vr` is a readable `T` with a valid value; `None` sends the call to the full path.
    #[inline(always)]
    pub(crate) fn read_quietly<T: Scalar>(&self, f: Function, vr: u32) -> Option<T> {
        if self.is_quiet_and_allowed(f) { self.read_valid(vr) } else { None }
    }

    #[inline(never)]
    fn get_many<T: Scalar + fmt::Debug>(&mut self, f: Function, vrs: &[u32], out: &mut [T]) -> Status {
        if self.read_all_quietly(f, vrs, out) {
            return Status::Ok;
        }
        self.get_checked(f, vrs, out)
    }

    /// The fast path of a get `f` of any number of values: whether it read them all, which it
    /// does if the call is quiet and allowed, the lengths agree and each `vr` is a readable `T`
    /// with a valid value; `false` sends the call to the full path (which may overwrite `out`).
    #[inline(always)]
    pub(crate) fn read_all_quietly<T: Scalar>(&self, f: Function, vrs: &[u32], out: &mut [T]) -> bool {
        // Through the table (an indirect call per value), not the one-value jump table: in a
        // loop, LLVM hoists every arm's loads and products out of it, and a two-value get then
        // computes all the plant's rates before reading anything.
        let read = |vr: u32| S::VARIABLES.get(vr as usize).and_then(|var| T::read(&var.access, &self.slave));
        self.is_quiet_and_allowed(f)
            && vrs.len() == out.len()
            && vrs
                .iter()
                .zip(out.iter_mut())
                .all(|(&vr, slot)| read(vr).filter(|v| v.is_valid()).map(|v| *slot = v).is_some())
    }

    /// The value of `vr` if it exists, has type `T` and is valid (finite).
    #[inline(always)]
    fn read_valid<T: Scalar>(&self, vr: u32) -> Option<T> {
        T::read_vr(&self.slave, vr).filter(|v| v.is_valid())
    }

    #[inline(never)]
    fn get_checked<T: Scalar + fmt::Debug>(&mut self, f: Function, vrs: &[u32], out: &mut [T]) -> Status {
        Self::status(self.call(
            f,
            |w| write!(w, "nvr={}", vrs.len()),
            |this| {
                check_lengths(vrs.len(), out.len())?;
                // In state Error values are for debugging only (FMI 2.0.4 §2.1.3) and may be anything.
                let debugging = this.state() == State::Error;
                for (&vr, slot) in vrs.iter().zip(out.iter_mut()) {
                    let var = this.var(vr, T::TYPE)?;
                    // The type was checked just above, so `read` cannot miss.
                    let value = T::read(&var.access, &this.slave).ok_or_else(|| {
                        Failure::rejected(format_args!("variable {} (vr {vr}) cannot be read", var.name()))
                    })?;
                    if !debugging && value.reject().is_some() {
                        return Err(overflowed(var.name(), vr, format_args!("{value:?}")));
                    }
                    *slot = value;
                }
                Ok(())
            },
        ))
    }

    /// The common case of a set in a few instructions per value; the rest: [`Self::set_checked`].
    #[inline(always)]
    fn set<T: Scalar + fmt::Debug>(&mut self, f: Function, vrs: &[u32], values: &[T]) -> Status {
        // One value apart, as in `get`.
        if let ([vr], [value]) = (vrs, values) {
            if self.write_quietly(f, *vr, *value) {
                return Status::Ok;
            }
        }
        self.set_many(f, vrs, values)
    }

    /// The fast path of a one-value set `f`: whether it wrote `value` to `vr`, which it does if
    /// the call is quiet and allowed, `vr` a `T` that may be set now and `value` valid; `false`
    /// sends the call to the full path.
    #[inline(always)]
    pub(crate) fn write_quietly<T: Scalar>(&mut self, f: Function, vr: u32, value: T) -> bool {
        // `write_vr` checks the variable's type and whether it may be set now, and writes.
        let state = self.state();
        self.is_quiet_and_allowed(f) && value.is_valid() && T::write_vr(&mut self.slave, state, vr, value)
    }

    #[inline(never)]
    fn set_many<T: Scalar + fmt::Debug>(&mut self, f: Function, vrs: &[u32], values: &[T]) -> Status {
        if self.write_all_quietly(f, vrs, values) {
            return Status::Ok;
        }
        self.set_checked(f, vrs, values)
    }

    /// The fast path of a set `f` of any number of values: whether it wrote them all, which it
    /// does if the call is quiet and allowed, the lengths agree and each `vr` is a `T` that may
    /// be set now with a valid value, all checked before any is written; `false` (nothing
    /// written) sends the call to the full path.
    #[inline(always)]
    pub(crate) fn write_all_quietly<T: Scalar>(&mut self, f: Function, vrs: &[u32], values: &[T]) -> bool {
        if !(self.is_quiet_and_allowed(f)
            && vrs.len() == values.len()
            && vrs.iter().zip(values).all(|(&vr, &value)| self.may_write(vr, value)))
        {
            return false;
        }
        let state = self.state();
        for (&vr, &value) in vrs.iter().zip(values) {
            // The jump table's setters are inlined; the others (fixed parameters) through the table.
            if !T::write_vr(&mut self.slave, state, vr, value) {
                T::write(&S::VARIABLES[vr as usize].access, &mut self.slave, value);
            }
        }
        true
    }

    /// Whether `vr` exists, has type `T`, may be set now, and `value` is valid (finite).
    #[inline(always)]
    fn may_write<T: Scalar>(&self, vr: u32, value: T) -> bool {
        S::VARIABLES
            .get(vr as usize)
            .is_some_and(|var| var.var_type() == T::TYPE && var.is_settable_now(self.state()) && value.is_valid())
    }

    /// Validates every value reference and value before writing any of them.
    #[inline(never)]
    fn set_checked<T: Scalar + fmt::Debug>(&mut self, f: Function, vrs: &[u32], values: &[T]) -> Status {
        Self::status(self.call(
            f,
            |w| write!(w, "nvr={}", vrs.len()),
            |this| {
                check_lengths(vrs.len(), values.len())?;
                for (&vr, &value) in vrs.iter().zip(values) {
                    let var = this.var(vr, T::TYPE)?;
                    this.check_settable(var, vr)?;
                    if let Some(why) = value.reject() {
                        return Err(Failure::rejected(format_args!(
                            "variable {} (vr {vr}): {why}, got {value:?}",
                            var.name()
                        )));
                    }
                }
                // All checked: write without allocating (this is on every step's path).
                for (&vr, &value) in vrs.iter().zip(values) {
                    T::write(&S::VARIABLES[vr as usize].access, &mut this.slave, value);
                }
                Ok(())
            },
        ))
    }

    /// The whole state of this instance in the serialized form of [`format`].
    fn save(&mut self) -> Outcome<Vec<u8>> {
        if self.state() == State::Error {
            return Err(Failure::rejected(
                "the instance is in state Error, so its state is undefined and is not saved (fmi2Reset or fmi2SetFMUstate first)",
            ));
        }
        let fmi =
            FmiPart { state: self.state(), interface: self.interface(), start_time: self.start_time, time: self.time };
        let mut writer = StateWriter::new(self.standard, &self.identity(), S::MODEL_NAME, &fmi);
        for var in S::VARIABLES.iter().filter(|v| v.is_settable()) {
            writer.field(var.name(), var.value(&self.slave));
        }
        writer.begin_model_state();
        self.slave.state_fields(&mut StateFields::saving(&mut writer));
        Ok(writer.finish())
    }

    /// Rebuilds a slave from a serialized state without touching this instance.
    fn rebuild(&self, bytes: &[u8]) -> Result<(S, FmiPart), String> {
        let snapshot = format::decode(bytes, self.standard, &self.identity())?;
        let fmi = snapshot.fmi;
        if fmi.interface != self.interface() {
            return Err(format!(
                "it is a state of an {} instance and this one is {}",
                fmi.interface.c_name_in(self.standard),
                self.interface().c_name_in(self.standard)
            ));
        }
        if !(fmi.start_time.is_finite() && fmi.time.is_finite() && fmi.time >= fmi.start_time) {
            return Err(format!("invalid times: startTime {}, time {}", fmi.start_time, fmi.time));
        }
        let mut slave = S::new();
        let mut used = vec![false; snapshot.variables.len()];
        for var in S::VARIABLES.iter().filter(|v| v.is_settable()) {
            let i = snapshot
                .variables
                .iter()
                .position(|(name, _)| name == var.name())
                .ok_or_else(|| format!("variable {} is missing", var.name()))?;
            used[i] = true;
            var.restore(&mut slave, snapshot.variables[i].1)?;
        }
        if let Some(i) = used.iter().position(|&u| !u) {
            return Err(format!("variable {} is not a settable variable of this FMU", snapshot.variables[i].0));
        }
        if fmi.state != State::Instantiated {
            slave.enter_initialization(fmi.start_time);
        }
        if !matches!(fmi.state, State::Instantiated | State::InitializationMode) {
            slave.exit_initialization(fmi.start_time).map_err(|e| format!("its parameters are rejected: {e}"))?;
        }
        if fmi.interface == Interface::ModelExchange && fmi.state != State::Instantiated {
            slave.set_time(fmi.time);
        }
        let mut fields = StateFields::restoring(&snapshot.model);
        slave.state_fields(&mut fields);
        fields.finish()?;
        Ok((slave, fmi))
    }

    /// `fmi2DoStep` with every check reported (the fast path is [`Self::step_quietly`]).
    #[inline(never)]
    pub(crate) fn do_step_checked(&mut self, t: f64, h: f64) -> Status {
        Self::status(self.call(
            Function::DoStep,
            |w| write!(w, "currentCommunicationPoint={t}, communicationStepSize={h}"),
            |this| {
                match this.step_arguments(t, h) {
                    Ok(()) => {}
                    Err(StepArguments::Invalid) => {
                        return Err(Failure::rejected(format_args!(
                            "communicationStepSize must be finite and > 0 and end at a finite time, got {h}"
                        )));
                    }
                    Err(StepArguments::NotTheLastPoint) => {
                        return Err(Failure::rejected(format_args!(
                            "currentCommunicationPoint {t} does not match the end of the previous step ({})",
                            this.time
                        )));
                    }
                    Err(StepArguments::PastStop(stop)) => {
                        return Err(Failure::rejected(format_args!("a step to {} would pass stopTime {stop}", t + h)));
                    }
                }
                this.slave.do_step(t, h).map_err(|e| Failure::model(e.0))?;
                this.time = t + h;
                Ok(())
            },
        ))
    }

    /// The checks of `fmi2DoStep`'s arguments, shared by its fast and its reporting path.
    #[inline(always)]
    fn step_arguments(&self, t: f64, h: f64) -> Result<(), StepArguments> {
        // Compares, not `is_finite()`, which LLVM lowers to a dozen integer instructions
        // (NaN fails each compare): `0 < h <= MAX` and `|t + h| <= MAX`.
        if !(h > 0.0 && h <= f64::MAX && (t + h).abs() <= f64::MAX) {
            return Err(StepArguments::Invalid);
        }
        if !is_close(t, self.time, h) {
            return Err(StepArguments::NotTheLastPoint);
        }
        match self.stop_time {
            Some(stop) if t + h > stop && !is_close(t + h, stop, h) => Err(StepArguments::PastStop(stop)),
            _ => Ok(()),
        }
    }

    /// The fast path of `fmi2DoStep`: the full path's checks, then the step. `None` (the call is
    /// logged, not allowed or its arguments wrong) sends the call to the full path, which checks
    /// again and reports; a failed step is reported from its error.
    #[inline(always)]
    pub(crate) fn step_quietly(&mut self, t: f64, h: f64) -> Option<Status> {
        if !(self.is_quiet_and_allowed(Function::DoStep) && self.step_arguments(t, h).is_ok()) {
            return None;
        }
        Some(match self.slave.do_step(t, h) {
            Ok(()) => {
                self.time = t + h;
                Status::Ok
            }
            Err(e) => self.step_failed(e),
        })
    }

    #[cold]
    #[inline(never)]
    fn step_failed(&mut self, e: crate::ModelError) -> Status {
        self.fail(Function::DoStep, Failure::model(e.0))
    }

    #[inline]
    fn check_settable(&self, var: &Var<S>, vr: u32) -> Outcome {
        if var.is_settable_now(self.state()) {
            Ok(())
        } else {
            Err(not_settable(var.name(), var.is_settable(), var.get_variability(), vr, self.state()))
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
fn wrong_interface(standard: Standard, this: Interface, other: Interface) -> Failure {
    let (this, other) = (this.c_name_in(standard), other.c_name_in(standard));
    Failure::rejected(format_args!("not a function of this instance's interface ({this}; it belongs to {other})"))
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
fn bad_reference(vr: u32, found: Option<(&str, VarType)>, expected: VarType) -> Failure {
    match found {
        None => Failure::rejected(format_args!("value reference {vr} does not exist")),
        Some((name, actual)) => {
            let (actual, expected) = (actual.as_str(), expected.as_str());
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

/// An instance behind the C ABI, with the slave type erased.
pub trait Component: crate::model_exchange::ModelExchangeCalls + Send {
    fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Status;
    fn setup_experiment(&mut self, tolerance: Option<f64>, start_time: f64, stop_time: Option<f64>) -> Status;
    fn enter_initialization_mode(&mut self) -> Status;
    fn exit_initialization_mode(&mut self) -> Status;
    fn terminate(&mut self) -> Status;
    fn reset(&mut self) -> Status;
    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Status;
    fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> Status;
    fn get_boolean(&mut self, vrs: &[u32], values: &mut [CBool]) -> Status;
    /// No strings are declared: succeeds only for an empty list.
    fn get_string(&mut self, vrs: &[u32]) -> Status;
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Status;
    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Status;
    fn set_boolean(&mut self, vrs: &[u32], values: &[CBool]) -> Status;
    fn set_string(&mut self, vrs: &[u32]) -> Status;
    fn do_step(&mut self, current_time: f64, step: f64) -> Status;
    fn real_status(&mut self, kind: StatusKind) -> Result<f64, Status>;
    fn boolean_status(&mut self, kind: StatusKind) -> Result<bool, Status>;
    /// `fmi2GetStatus`, `fmi2GetIntegerStatus`, `fmi2GetStringStatus`: nothing to report.
    fn no_status(&mut self, f: Function, kind: StatusKind) -> Status;
    /// An optional function this slave does not implement.
    fn unsupported(&mut self, f: Function) -> Status;
    /// Rejects a call whose arguments the boundary found invalid (NULL pointer, bad enum).
    fn reject(&mut self, f: Function, message: &str) -> Status;
    /// Logs `name: message` and returns `Error`, changing nothing: a function of a standard's
    /// face that the core has no counterpart of (one that FMU does not offer).
    fn reject_named(&mut self, name: &str, message: &str) -> Status;
    /// The current time: the last communication point (Co-Simulation) or `fmi2SetTime`'s.
    fn current_time(&self) -> f64;
    /// The number of variables in the model's table (FMI 3.0's `time` has the next value reference).
    fn variable_count(&self) -> usize;
    /// The numbers of continuous states and of event indicators.
    fn sizes(&self) -> (usize, usize);
    /// Whether the instance was created for Model Exchange.
    fn is_model_exchange(&self) -> bool;
    /// The call panicked: log and poison.
    fn poison(&mut self, f: Function, message: &str);
    /// `fmi2GetFMUstate`: saves into the live state `reuse` if given, else into a new one.
    fn get_fmu_state(&mut self, reuse: Option<usize>) -> Result<usize, Status>;
    fn set_fmu_state(&mut self, handle: usize) -> Status;
    fn free_fmu_state(&mut self, handle: usize) -> Status;
    fn serialized_fmu_state_size(&mut self, handle: usize) -> Result<usize, Status>;
    fn serialize_fmu_state(&mut self, handle: usize, out: &mut [u8]) -> Status;
    fn deserialize_fmu_state(&mut self, bytes: &[u8]) -> Result<usize, Status>;
}

impl<S: Slave> Component for Instance<S> {
    fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Status {
        let args = |w: &mut fmt::Formatter<'_>| write!(w, "loggingOn={on}, categories={categories:?}");
        Self::status(self.call(Function::SetDebugLogging, args, |this| {
            let result = this.logger.set_debug_logging(on, categories);
            this.mode.set_logs_calls(this.logger.is_enabled(Category::Calls));
            result.map_err(Failure::rejected)
        }))
    }

    fn setup_experiment(&mut self, tolerance: Option<f64>, start_time: f64, stop_time: Option<f64>) -> Status {
        let defined = |x: Option<f64>| x.map_or_else(|| "undefined".to_owned(), |x| x.to_string());
        let (tol, stop) = (defined(tolerance), defined(stop_time));
        let args = |w: &mut fmt::Formatter<'_>| write!(w, "tolerance={tol}, startTime={start_time}, stopTime={stop}");
        Self::status(self.call(Function::SetupExperiment, args, |this| {
            if !start_time.is_finite() {
                return Err(Failure::rejected(format_args!("startTime must be finite, got {start_time}")));
            }
            if let Some(stop) = stop_time.filter(|&stop| stop.is_nan() || stop < start_time) {
                return Err(Failure::rejected(format_args!("stopTime {stop} is before startTime {start_time}")));
            }
            (this.start_time, this.stop_time, this.time) = (start_time, stop_time, start_time);
            Ok(())
        }))
    }

    fn enter_initialization_mode(&mut self) -> Status {
        Self::status(self.call(Function::EnterInitializationMode, no_args, |this| {
            this.slave.enter_initialization(this.start_time);
            this.set_state(State::InitializationMode);
            Ok(())
        }))
    }

    fn exit_initialization_mode(&mut self) -> Status {
        Self::status(self.call(Function::ExitInitializationMode, no_args, |this| {
            this.slave.exit_initialization(this.start_time).map_err(|e| Failure::model(e.0))?;
            this.time = this.start_time;
            let state = match this.interface() {
                Interface::CoSimulation => State::StepComplete,
                Interface::ModelExchange => {
                    this.slave.set_time(this.start_time);
                    State::EventMode
                }
            };
            this.set_state(state);
            Ok(())
        }))
    }

    fn terminate(&mut self) -> Status {
        Self::status(self.call(Function::Terminate, no_args, |this| {
            this.set_state(State::Terminated);
            Ok(())
        }))
    }

    fn reset(&mut self) -> Status {
        Self::status(self.call(Function::Reset, no_args, |this| {
            this.slave = S::new();
            this.set_state(State::Instantiated);
            (this.start_time, this.stop_time, this.time) = (0.0, None, 0.0);
            Ok(())
        }))
    }

    #[inline(always)] // into `ffi::hot`: one frame for the call
    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Status {
        self.get(Function::GetReal, vrs, values)
    }

    fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> Status {
        self.get(Function::GetInteger, vrs, values)
    }

    fn get_boolean(&mut self, vrs: &[u32], values: &mut [CBool]) -> Status {
        self.get(Function::GetBoolean, vrs, values)
    }

    fn get_string(&mut self, vrs: &[u32]) -> Status {
        no_strings(self, Function::GetString, vrs)
    }

    #[inline(always)] // into `ffi::hot`: one frame for the call
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Status {
        self.set(Function::SetReal, vrs, values)
    }

    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Status {
        self.set(Function::SetInteger, vrs, values)
    }

    fn set_boolean(&mut self, vrs: &[u32], values: &[CBool]) -> Status {
        self.set(Function::SetBoolean, vrs, values)
    }

    fn set_string(&mut self, vrs: &[u32]) -> Status {
        no_strings(self, Function::SetString, vrs)
    }

    fn do_step(&mut self, t: f64, h: f64) -> Status {
        self.step_quietly(t, h).unwrap_or_else(|| self.do_step_checked(t, h))
    }

    fn real_status(&mut self, kind: StatusKind) -> Result<f64, Status> {
        self.call(
            Function::GetRealStatus,
            |w| write!(w, "{kind:?}"),
            |this| match kind {
                StatusKind::LastSuccessfulTime => Ok(this.time),
                _ => Err(Failure::discard(format_args!("{kind:?} is not a Real status"))),
            },
        )
    }

    fn boolean_status(&mut self, kind: StatusKind) -> Result<bool, Status> {
        self.call(
            Function::GetBooleanStatus,
            |w| write!(w, "{kind:?}"),
            |_| match kind {
                // The slave never asks the master to stop early.
                StatusKind::Terminated => Ok(false),
                _ => Err(Failure::discard(format_args!("{kind:?} is not a Boolean status"))),
            },
        )
    }

    fn no_status(&mut self, f: Function, kind: StatusKind) -> Status {
        Self::status(self.call(
            f,
            |w| write!(w, "{kind:?}"),
            |_| Err(Failure::discard(format_args!("{kind:?} is not available (canRunAsynchronuously=false)"))),
        ))
    }

    fn unsupported(&mut self, f: Function) -> Status {
        Self::status(
            self.call(f, no_args, |_| {
                Err(Failure::rejected(format_args!("not supported ({})", f.missing_capability())))
            }),
        )
    }

    fn reject(&mut self, f: Function, message: &str) -> Status {
        Self::status(self.call(f, no_args, |_| Err(Failure::rejected(message))))
    }

    fn reject_named(&mut self, name: &str, message: &str) -> Status {
        let mut message = Message::of(format_args!("{name}: {message}"));
        self.logger.log(Status::Error, Category::StatusError, &mut message);
        Status::Error
    }

    fn current_time(&self) -> f64 {
        self.time
    }

    fn variable_count(&self) -> usize {
        S::VARIABLES.len()
    }

    fn sizes(&self) -> (usize, usize) {
        (S::CONTINUOUS_STATES.len(), S::EVENT_INDICATORS)
    }

    fn is_model_exchange(&self) -> bool {
        self.interface() == Interface::ModelExchange
    }

    fn poison(&mut self, f: Function, message: &str) {
        self.set_state(State::Error);
        let mut message = Message::of(format_args!("{}: panic: {message}", f.c_name_in(self.standard)));
        self.logger.log(Status::Error, Category::StatusError, &mut message);
    }

    fn get_fmu_state(&mut self, reuse: Option<usize>) -> Result<usize, Status> {
        self.call(
            Function::GetFmuState,
            |w| write!(w, "reuse={reuse:?}"),
            |this| {
                let bytes = this.save()?;
                match reuse {
                    Some(handle) => store::replace(handle, bytes).map(|()| handle).map_err(Failure::rejected),
                    None => Ok(store::insert(this.owner, bytes)),
                }
            },
        )
    }

    fn set_fmu_state(&mut self, handle: usize) -> Status {
        Self::status(self.call(
            Function::SetFmuState,
            |w| write!(w, "FMUstate={handle:#x}"),
            |this| {
                // Copied out first, so no model code runs while the store is locked.
                let bytes = store::with(handle, <[u8]>::to_vec).map_err(Failure::rejected)?;
                let (slave, fmi) = this
                    .rebuild(&bytes)
                    .map_err(|e| Failure::rejected(format_args!("cannot restore this FMU state: {e}")))?;
                // stopTime stays this instance's own: it belongs to the experiment, not to the state.
                this.slave = slave;
                this.set_state(fmi.state);
                (this.start_time, this.time) = (fmi.start_time, fmi.time);
                Ok(())
            },
        ))
    }

    fn free_fmu_state(&mut self, handle: usize) -> Status {
        Self::status(self.call(
            Function::FreeFmuState,
            |w| write!(w, "FMUstate={handle:#x}"),
            |_| store::remove(handle).map_err(Failure::rejected),
        ))
    }

    fn serialized_fmu_state_size(&mut self, handle: usize) -> Result<usize, Status> {
        self.call(
            Function::SerializedFmuStateSize,
            |w| write!(w, "FMUstate={handle:#x}"),
            |_| store::with(handle, <[u8]>::len).map_err(Failure::rejected),
        )
    }

    fn serialize_fmu_state(&mut self, handle: usize, out: &mut [u8]) -> Status {
        let size = out.len();
        let args = |w: &mut fmt::Formatter<'_>| write!(w, "FMUstate={handle:#x}, size={size}");
        Self::status(self.call(Function::SerializeFmuState, args, |_| {
            store::with(handle, |bytes| match out.get_mut(..bytes.len()) {
                Some(head) => {
                    head.copy_from_slice(bytes);
                    Ok(())
                }
                None => Err(format!(
                    "size {} is smaller than the serialized state ({} bytes, from fmi2SerializedFMUstateSize)",
                    out.len(),
                    bytes.len()
                )),
            })
            .and_then(|written| written)
            .map_err(Failure::rejected)
        }))
    }

    fn deserialize_fmu_state(&mut self, bytes: &[u8]) -> Result<usize, Status> {
        self.call(
            Function::DeSerializeFmuState,
            |w| write!(w, "size={}", bytes.len()),
            |this| {
                // Checked in full now (a trial rebuild), so a bad blob fails here, not at fmi2SetFMUstate.
                this.rebuild(bytes)
                    .map_err(|e| Failure::rejected(format_args!("cannot deserialize this FMU state: {e}")))?;
                Ok(store::insert(this.owner, bytes.to_vec()))
            },
        )
    }
}

fn no_strings<S: Slave>(this: &mut Instance<S>, f: Function, vrs: &[u32]) -> Status {
    Instance::<S>::status(this.call(
        f,
        |w| write!(w, "nvr={}", vrs.len()),
        |_| match vrs.first() {
            None => Ok(()),
            Some(vr) => {
                Err(Failure::rejected(format_args!("value reference {vr} is not a String (this model declares none)")))
            }
        },
    ))
}

/// The GUID (FMI 2.0) or instantiation token (FMI 3.0) of slave `S`.
fn token<S: Slave>(standard: Standard) -> String {
    match standard {
        Standard::Fmi2 => guid::<S>(),
        Standard::Fmi3 => instantiation_token::<S>(),
    }
}

/// Creates instances of one slave type; `export_slave!` provides the one for the FMU.
pub trait Factory: Sync {
    /// The GUID (FMI 2.0) or the instantiation token (FMI 3.0).
    fn token(&self, standard: Standard) -> String;
    /// Checks the GUID or token and the interface and creates a fresh instance in state
    /// Instantiated.
    fn instantiate(
        &self,
        standard: Standard,
        token: &str,
        interface: Interface,
        logger: Logger,
    ) -> Result<Box<dyn Component>, (Logger, String)>;
}

/// The [`Factory`] of slave type `S`.
pub struct FactoryOf<S>(std::marker::PhantomData<fn() -> S>);

impl<S> FactoryOf<S> {
    pub const NEW: Self = Self(std::marker::PhantomData);
}

impl<S> fmt::Debug for FactoryOf<S> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("FactoryOf")
    }
}

impl<S: Slave> Factory for FactoryOf<S> {
    fn token(&self, standard: Standard) -> String {
        token::<S>(standard)
    }

    fn instantiate(
        &self,
        standard: Standard,
        token: &str,
        interface: Interface,
        logger: Logger,
    ) -> Result<Box<dyn Component>, (Logger, String)> {
        let expected = self.token(standard);
        if token != expected {
            return Err((
                logger,
                match standard {
                    Standard::Fmi2 => format!("Wrong GUID {token}. Expected {expected}."),
                    Standard::Fmi3 => format!("Wrong instantiationToken {token}. Expected {expected}."),
                },
            ));
        }
        if interface == Interface::ModelExchange && !S::MODEL_EXCHANGE {
            let what = match standard {
                Standard::Fmi2 => "fmuType fmi2ModelExchange",
                Standard::Fmi3 => "fmi3InstantiateModelExchange",
            };
            return Err((logger, format!("{what} is not supported: this FMU is co-simulation only")));
        }
        Ok(Box::new(Instance::<S>::of_standard(standard, interface, logger)))
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use std::sync::{Arc, Mutex};

    use super::*;
    use crate::{Causality::*, DefaultExperiment, ModelError};

    /// y = k * u, sampled at `do_step`; fails if u is negative at a step.
    #[derive(Debug)]
    pub(crate) struct Toy {
        u: f64,
        y: f64,
        k: f64,
        g: f64,
        n: i32,
        on: bool,
    }

    /// Written `V::real`, not `Var::real`: the element type cannot reach a closure inside a method chain.
    type V = Var<Toy>;

    static VARS: [V; 6] = [
        V::real("u", Input, |s| s.u).set_real(|s, v| s.u = v).unit("m"),
        V::real("y", Output, |s| s.y).unit("m"),
        V::real("k", Parameter, |s| s.k).set_real(|s, v| s.k = v).unit("1"),
        V::real("g", Parameter, |s| s.g).set_real(|s, v| s.g = v).variability(Variability::Tunable),
        V::integer("n", Output, |s| s.n),
        V::boolean("on", Input, |s| s.on).set_boolean(|s, v| s.on = v),
    ];

    impl Slave for Toy {
        const MODEL_NAME: &'static str = "Toy";
        const DESCRIPTION: &'static str = "gain";
        const DEFAULT_EXPERIMENT: DefaultExperiment =
            DefaultExperiment { start_time: 0.0, stop_time: 1.0, step_size: 0.1, tolerance: None };
        const VARIABLES: &'static [Var<Self>] = &VARS;
        fn new() -> Self {
            Self { u: 0.0, y: 0.0, k: 2.0, g: 1.0, n: 0, on: true }
        }
        fn exit_initialization(&mut self, _: f64) -> Result<(), ModelError> {
            if self.k > 100.0 { Err("k too large".into()) } else { Ok(()) }
        }
        fn do_step(&mut self, _: f64, _: f64) -> Result<(), ModelError> {
            if self.u < 0.0 {
                return Err("u < 0".into());
            }
            self.y = self.k * self.g * self.u;
            self.n += 1;
            Ok(())
        }
        fn state_fields(&mut self, fields: &mut crate::StateFields<'_>) {
            fields.real("y", &mut self.y);
            fields.integer("n", &mut self.n);
        }
    }

    type Messages = Arc<Mutex<Vec<(Status, String, String)>>>;

    fn instance() -> (Instance<Toy>, Messages) {
        let messages = Messages::default();
        let sink = messages.clone();
        let logger = Logger::new(
            Box::new(move |s, c, m| sink.lock().unwrap().push((s, c.name().into(), m.to_string_lossy().into()))),
            false,
        );
        (Instance::new(logger), messages)
    }

    fn initialized() -> (Instance<Toy>, Messages) {
        let (mut i, m) = instance();
        assert_eq!(i.setup_experiment(None, 0.0, Some(1.0)), Status::Ok);
        assert_eq!(i.enter_initialization_mode(), Status::Ok);
        assert_eq!(i.exit_initialization_mode(), Status::Ok);
        (i, m)
    }

    fn last(m: &Messages) -> String {
        m.lock().unwrap().last().map(|(_, c, msg)| format!("{c}: {msg}")).unwrap_or_default()
    }

    #[test]
    fn state_table_matches_fmi_2_0_4() {
        use Function::*;
        assert!(DoStep.is_allowed_in(State::StepComplete));
        for s in [State::Instantiated, State::InitializationMode, State::StepFailed, State::Terminated, State::Error] {
            assert!(!DoStep.is_allowed_in(s), "{s:?}");
        }
        assert!(Reset.is_allowed_in(State::Error) && SetDebugLogging.is_allowed_in(State::Error));
        assert!(!GetReal.is_allowed_in(State::Instantiated) && GetReal.is_allowed_in(State::Error));
        assert!(SetReal.is_allowed_in(State::Instantiated) && !SetReal.is_allowed_in(State::Terminated));
        assert!(Terminate.is_allowed_in(State::StepFailed) && !Terminate.is_allowed_in(State::Instantiated));
        assert_eq!(CancelStep.allowed_states(), 0);
        // Model Exchange: only Reals in Continuous-Time Mode (found by fmi2_host's ME matrix).
        assert!(SetReal.is_allowed_in(State::ContinuousTimeMode));
        for f in [SetInteger, SetBoolean, SetString] {
            assert!(!f.is_allowed_in(State::ContinuousTimeMode) && f.is_allowed_in(State::EventMode), "{f:?}");
        }
    }

    #[test]
    fn normal_sequence_steps_and_terminates() {
        let (mut i, _) = initialized();
        assert_eq!(i.set_real(&[0], &[1.5]), Status::Ok);
        assert_eq!(i.do_step(0.0, 0.5), Status::Ok);
        let mut out = [0.0];
        assert_eq!(i.get_real(&[1], &mut out), Status::Ok);
        assert_eq!(out, [3.0]);
        assert_eq!(i.real_status(StatusKind::LastSuccessfulTime), Ok(0.5));
        assert_eq!(i.boolean_status(StatusKind::Terminated), Ok(false));
        assert_eq!(i.terminate(), Status::Ok);
        assert_eq!(i.state(), State::Terminated);
    }

    #[test]
    fn illegal_call_is_logged_and_changes_nothing() {
        let (mut i, m) = instance();
        assert_eq!(i.do_step(0.0, 0.1), Status::Error);
        assert_eq!(last(&m), "logStatusError: fmi2DoStep: Illegal call sequence (state Instantiated).");
        assert_eq!(i.state(), State::Instantiated);
    }

    #[test]
    fn set_validates_everything_before_writing() {
        let (mut i, m) = instance();
        assert_eq!(i.set_real(&[0, 2], &[1.0, f64::NAN]), Status::Error);
        assert!(last(&m).contains("variable k (vr 2)"), "{}", last(&m));
        assert_eq!(i.slave().u, 0.0);
        assert_eq!(i.set_real(&[0, 1], &[1.0, 1.0]), Status::Error);
        assert!(last(&m).ends_with("variable y (vr 1) cannot be set"));
        assert_eq!(i.set_real(&[0, 4], &[1.0, 1.0]), Status::Error);
        assert!(last(&m).contains("is Integer, not Real"));
        assert_eq!(i.set_real(&[99], &[1.0]), Status::Error);
        assert_eq!(i.set_real(&[], &[]), Status::Ok);
        assert_eq!(i.set_boolean(&[5], &[CBool(0)]), Status::Ok);
        assert!(!i.slave().on);
        assert_eq!(i.slave().u, 0.0);
    }

    #[test]
    fn fixed_parameters_are_frozen_in_step_mode() {
        let (mut i, m) = initialized();
        assert_eq!(i.set_real(&[2], &[3.0]), Status::Error);
        assert!(last(&m).contains("is fixed and cannot be set in state StepComplete"));
        assert_eq!(i.set_real(&[3, 0], &[2.0, 1.0]), Status::Ok);
    }

    #[test]
    fn model_error_poisons_until_reset() {
        let (mut i, m) = initialized();
        i.set_real(&[0], &[-1.0]);
        assert_eq!(i.do_step(0.0, 0.1), Status::Error);
        assert_eq!(last(&m), "logStatusError: fmi2DoStep: u < 0");
        assert_eq!(i.state(), State::Error);
        assert_eq!(i.do_step(0.0, 0.1), Status::Error);
        assert_eq!(i.reset(), Status::Ok);
        assert_eq!((i.state(), i.slave().u), (State::Instantiated, 0.0));
    }

    #[test]
    fn exit_initialization_reports_model_errors() {
        let (mut i, _) = instance();
        i.set_real(&[2], &[1000.0]);
        i.enter_initialization_mode();
        assert_eq!(i.exit_initialization_mode(), Status::Error);
        assert_eq!(i.state(), State::Error);
    }

    #[test]
    fn do_step_checks_time_arguments() {
        let (mut i, m) = initialized();
        assert_eq!(i.do_step(0.0, 0.0), Status::Error);
        assert_eq!(i.do_step(0.0, f64::NAN), Status::Error);
        assert_eq!(i.do_step(0.1, 0.1), Status::Error);
        assert!(last(&m).contains("does not match"));
        assert_eq!(i.do_step(0.0, 1.5), Status::Error);
        assert!(last(&m).contains("stopTime"));
        assert_eq!(i.state(), State::StepComplete, "argument errors do not poison");
        // Infinite or far-off points are never close, however large the step (found by fmi2_host).
        for (t, h) in [(f64::INFINITY, 0.1), (f64::NEG_INFINITY, 0.1), (f64::NAN, 0.1), (1.0, 1e300), (0.0, f64::MAX)] {
            assert_eq!(i.do_step(t, h), Status::Error, "t = {t}, h = {h}");
            assert_eq!((i.state(), i.time), (State::StepComplete, 0.0));
        }
        // A master that accumulates t += 0.1 drifts off 0.1 * k; that must still be accepted.
        let mut t = 0.0;
        for _ in 0..10 {
            assert_eq!(i.do_step(t, 0.1), Status::Ok, "t = {t:e}");
            t += 0.1;
        }
        assert_ne!(t, 1.0);
    }

    #[test]
    fn debug_logging_filters_calls_but_never_errors() {
        let (mut i, m) = instance();
        i.enter_initialization_mode();
        assert!(m.lock().unwrap().is_empty());
        assert_eq!(i.set_debug_logging(true, &["logCalls"]), Status::Ok);
        i.exit_initialization_mode();
        assert_eq!(last(&m), "logCalls: fmi2ExitInitializationMode()");
        assert_eq!(i.set_debug_logging(true, &["logNonsense"]), Status::Error);
        assert!(last(&m).contains("unknown log category \"logNonsense\""));
        assert_eq!(i.set_debug_logging(false, &[]), Status::Ok);
        assert_eq!(i.set_debug_logging(true, &["logAll"]), Status::Ok);
    }

    #[test]
    fn strings_and_unsupported_functions_fail_cleanly() {
        let (mut i, m) = initialized();
        assert_eq!(i.get_string(&[]), Status::Ok);
        assert_eq!(i.get_string(&[0]), Status::Error);
        assert_eq!(i.unsupported(Function::GetDirectionalDerivative), Status::Error);
        assert_eq!(
            last(&m),
            "logStatusError: fmi2GetDirectionalDerivative: not supported (providesDirectionalDerivative=false)"
        );
        assert_eq!(i.no_status(Function::GetStatus, StatusKind::DoStepStatus), Status::Discard);
    }

    #[test]
    fn factory_checks_the_guid() {
        let factory = FactoryOf::<Toy>::NEW;
        let quiet = || Logger::new(Box::new(|_, _, _| {}), false);
        let Err((_, message)) = factory.instantiate(Standard::Fmi2, "{nope}", Interface::CoSimulation, quiet()) else {
            panic!()
        };
        assert!(message.starts_with("Wrong GUID {nope}"));
        assert!(factory.instantiate(Standard::Fmi2, &guid::<Toy>(), Interface::CoSimulation, quiet()).is_ok());
        // FMI 3.0 takes the instantiation token, which is not the GUID.
        let token = instantiation_token::<Toy>();
        assert_ne!(token, guid::<Toy>());
        assert!(factory.instantiate(Standard::Fmi3, &token, Interface::CoSimulation, quiet()).is_ok());
        let Err((_, message)) = factory.instantiate(Standard::Fmi3, &guid::<Toy>(), Interface::CoSimulation, quiet())
        else {
            panic!()
        };
        assert!(message.starts_with("Wrong instantiationToken"), "{message}");
    }

    fn run(i: &mut Instance<Toy>, from: usize, to: usize) -> Vec<(f64, i32)> {
        (from..to)
            .map(|k| {
                assert_eq!(i.set_real(&[0], &[k as f64 * 0.25]), Status::Ok);
                assert_eq!(i.do_step(k as f64 * 0.1, 0.1), Status::Ok);
                let (mut y, mut n) = ([0.0], [0]);
                i.get_real(&[1], &mut y);
                i.get_integer(&[4], &mut n);
                (y[0], n[0])
            })
            .collect()
    }

    #[test]
    fn a_saved_state_replays_bit_for_bit_here_and_in_another_instance() {
        let (mut i, _) = initialized();
        run(&mut i, 0, 3);
        let saved = i.get_fmu_state(None).unwrap();
        let first = run(&mut i, 3, 8);
        assert_eq!(i.set_fmu_state(saved), Status::Ok);
        assert_eq!(run(&mut i, 3, 8), first);
        let (mut other, _) = instance();
        assert_eq!(other.set_fmu_state(saved), Status::Ok);
        assert_eq!(other.state(), State::StepComplete);
        assert_eq!(run(&mut other, 3, 8), first);
        // Reuse: overwrite the saved state with the current one.
        assert_eq!(i.get_fmu_state(Some(saved)), Ok(saved));
        let size = i.serialized_fmu_state_size(saved).unwrap();
        let mut bytes = vec![0; size];
        assert_eq!(i.serialize_fmu_state(saved, &mut bytes), Status::Ok);
        let copy = other.deserialize_fmu_state(&bytes).unwrap();
        assert_eq!(other.set_fmu_state(copy), Status::Ok);
        assert_eq!(run(&mut other, 8, 10), run(&mut i, 8, 10));
    }

    #[test]
    fn a_state_keeps_the_instance_state_and_parameters() {
        let (mut i, _) = instance();
        i.set_real(&[2], &[5.0]);
        let fresh = i.get_fmu_state(None).unwrap();
        i.setup_experiment(None, 0.0, Some(1.0));
        i.enter_initialization_mode();
        i.exit_initialization_mode();
        run(&mut i, 0, 2);
        assert_eq!(i.set_fmu_state(fresh), Status::Ok);
        assert_eq!((i.state(), i.slave().k, i.slave().n), (State::Instantiated, 5.0, 0));
        assert_eq!(i.terminate(), Status::Error, "Instantiated again");
    }

    #[test]
    fn bad_blobs_are_refused_and_change_nothing() {
        let (mut i, m) = initialized();
        run(&mut i, 0, 2);
        let saved = i.get_fmu_state(None).unwrap();
        let mut good = vec![0; i.serialized_fmu_state_size(saved).unwrap()];
        i.serialize_fmu_state(saved, &mut good);
        let before = (i.slave().y, i.slave().n, i.time);
        let mut flipped = good.clone();
        flipped[good.len() / 2] ^= 0x40;
        let mut version = good.clone();
        version[8] = 9;
        for (bad, why) in [
            (&good[..good.len() - 1], "header says"),
            (&flipped[..], "corrupt"),
            (&version[..], "version 9"),
            (&[][..], "empty"),
            (&b"garbage!garbage!garbage!"[..], "magic"),
        ] {
            assert_eq!(i.deserialize_fmu_state(bad), Err(Status::Error));
            assert!(last(&m).contains(why), "{why}: {}", last(&m));
            assert_eq!((i.slave().y, i.slave().n, i.time), before);
            assert_eq!(i.state(), State::StepComplete);
        }
        assert_eq!(i.set_fmu_state(12345), Status::Error);
        assert!(last(&m).contains("not a live FMU state"), "{}", last(&m));
        let mut short = vec![0; good.len() - 1];
        assert_eq!(i.serialize_fmu_state(saved, &mut short), Status::Error);
    }

    #[test]
    fn states_are_freed_by_free_and_with_their_instance() {
        let (mut i, _) = initialized();
        let owner = i.owner;
        let a = i.get_fmu_state(None).unwrap();
        let _b = i.get_fmu_state(None).unwrap();
        assert_eq!(store::count_of(owner), 2);
        assert_eq!(i.free_fmu_state(a), Status::Ok);
        assert_eq!(i.free_fmu_state(a), Status::Error, "double free is refused");
        assert_eq!(i.set_fmu_state(a), Status::Error, "use after free is refused");
        assert_eq!(store::count_of(owner), 1);
        assert_eq!(i.reset(), Status::Ok);
        assert_eq!(store::count_of(owner), 1, "fmi2Reset keeps states");
        drop(i);
        assert_eq!(store::count_of(owner), 0);
    }

    #[test]
    fn an_instance_in_state_error_is_not_saved_but_can_be_restored() {
        let (mut i, m) = initialized();
        let good = i.get_fmu_state(None).unwrap();
        i.set_real(&[0], &[-1.0]);
        assert_eq!(i.do_step(0.0, 0.1), Status::Error);
        assert_eq!(i.get_fmu_state(None), Err(Status::Error));
        assert!(last(&m).contains("state Error"));
        assert_eq!(i.set_fmu_state(good), Status::Ok);
        assert_eq!((i.state(), i.slave().u), (State::StepComplete, 0.0));
        assert_eq!(i.do_step(0.0, 0.1), Status::Ok);
    }

    #[test]
    fn stop_time_belongs_to_the_restoring_instance() {
        let (mut i, _) = initialized(); // stopTime 1
        run(&mut i, 0, 9);
        let saved = i.get_fmu_state(None).unwrap();
        assert_eq!(i.do_step(0.9, 0.2), Status::Error, "past this instance's stopTime");
        let (mut fresh, _) = instance(); // no stopTime
        assert_eq!(fresh.set_fmu_state(saved), Status::Ok);
        assert_eq!(fresh.do_step(0.9, 0.2), Status::Ok, "resumed to a later stop time");
    }

    #[test]
    fn an_overflowed_value_is_an_error_not_a_result() {
        let (mut i, m) = initialized();
        assert_eq!(i.set_real(&[0, 3], &[1e308, 10.0]), Status::Ok);
        assert_eq!(i.do_step(0.0, 0.1), Status::Ok);
        let mut y = [0.0];
        assert_eq!(i.get_real(&[1], &mut y), Status::Error, "y = 2*10*1e308 overflows");
        assert!(last(&m).contains("variable y (vr 1) evaluates to inf"), "{}", last(&m));
        assert_eq!(i.state(), State::StepComplete);
        assert_eq!(i.set_real(&[0], &[1.0]), Status::Ok);
        assert_eq!(i.do_step(0.1, 0.1), Status::Ok);
        assert_eq!((i.get_real(&[1], &mut y), y), (Status::Ok, [20.0]));
    }
}
