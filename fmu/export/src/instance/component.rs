//! [`Component`]: an instance behind the C ABI with its slave type erased, the calls every face makes.
use std::fmt;

use super::*;
use crate::calls::StatusKind;
use crate::var::CBool;

macro_rules! define_typed {
    ($(($variant:ident, $t:ty, $ctor:ident, $setter:ident, $tag:literal, $name:literal, $get:ident, $set:ident)),* $(,)?) => {
        /// The values of a get of one of FMI 3.0's other types, to be written.
        #[derive(Debug)]
        pub enum TypedMut<'a> {
            $(
                #[doc = concat!("`", $name, "` values.")]
                $variant(&'a mut [$t]),
            )*
        }

        /// The values of a set of one of FMI 3.0's other types.
        #[derive(Debug, Clone, Copy)]
        pub enum Typed<'a> {
            $(
                #[doc = concat!("`", $name, "` values.")]
                $variant(&'a [$t]),
            )*
        }

        impl<S: Model> Instance<S> {
            fn get_typed_values(&mut self, vrs: &[u32], values: TypedMut<'_>) -> Status {
                match values {
                    $(TypedMut::$variant(values) => self.get(Function::$get, vrs, values),)*
                }
            }

            fn set_typed_values(&mut self, vrs: &[u32], values: Typed<'_>) -> Status {
                match values {
                    $(Typed::$variant(values) => self.set(Function::$set, vrs, values),)*
                }
            }
        }
    };
}
crate::numeric_types::with_fmi3_numeric_types!(define_typed);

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
    /// The String variables `vrs` as C strings, valid until the next String get.
    fn get_string(&mut self, vrs: &[u32]) -> Result<&[std::ffi::CString], Status>;
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Status;
    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Status;
    fn set_boolean(&mut self, vrs: &[u32], values: &[CBool]) -> Status;
    /// Sets the String variables `vrs` to `values` (the face checked them: not NULL, UTF-8).
    fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Status;
    /// The Binary variables `vrs`, copied, valid until the next Binary get.
    fn get_binary(&mut self, vrs: &[u32]) -> Result<&[Vec<u8>], Status>;
    /// Sets the Binary variables `vrs` to `values`.
    fn set_binary(&mut self, vrs: &[u32], values: &[&[u8]]) -> Status;
    /// A get of one of FMI 3.0's other types (`fmi3GetFloat32` to `fmi3GetUInt64`).
    fn get_typed(&mut self, vrs: &[u32], values: TypedMut<'_>) -> Status;
    /// A set of one of FMI 3.0's other types.
    fn set_typed(&mut self, vrs: &[u32], values: Typed<'_>) -> Status;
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
    /// The number of variables in the model's table (FMI 3.0's `time` has the next value
    /// reference, unless the table declares its own).
    fn variable_count(&self) -> usize;
    /// Whether the model's table declares its independent variable ([`crate::Causality::Independent`]):
    /// then FMI 3.0's value references are the indices, and there is no `time` past the table.
    fn time_declared(&self) -> bool;
    /// Whether the model has ended the simulation ([`crate::Model::terminated`]).
    fn model_terminated(&self) -> bool;
    /// Whether the model's table has arrays: then FMI 3.0's numeric gets and sets count values.
    fn has_arrays(&self) -> bool;
    /// The numbers of continuous states and of event indicators.
    fn sizes(&self) -> (usize, usize);
    /// The interface the instance was created for.
    fn interface(&self) -> Interface;
    /// The call panicked: log and poison.
    fn poison(&mut self, f: Function, message: &str);
    /// `fmi2GetFMUstate`: saves into the live state `reuse` if given, else into a new one.
    fn get_fmu_state(&mut self, reuse: Option<usize>) -> Result<usize, Status>;
    fn set_fmu_state(&mut self, handle: usize) -> Status;
    fn free_fmu_state(&mut self, handle: usize) -> Status;
    fn serialized_fmu_state_size(&mut self, handle: usize) -> Result<usize, Status>;
    fn serialize_fmu_state(&mut self, handle: usize, out: &mut [u8]) -> Status;
    fn deserialize_fmu_state(&mut self, bytes: &[u8]) -> Result<usize, Status>;
    /// Co-Simulation with event mode: whether the last `doStep` ended on a time event, which
    /// the importer then handles in Event Mode.
    fn step_ended_at_event(&self) -> bool;
    /// `fmi3EnterStepMode`: from Event Mode back to stepping.
    fn enter_step_mode(&mut self) -> Status;
    /// `fmi3EnterConfigurationMode`: from Instantiated, to set structural parameters.
    fn enter_configuration_mode(&mut self) -> Status;
    /// `fmi3ExitConfigurationMode`: back to Instantiated.
    fn exit_configuration_mode(&mut self) -> Status;
    /// `fmi3ActivateModelPartition`: the clock `clock` ticked at `time`.
    fn activate_model_partition(&mut self, clock: u32, time: f64) -> Status;
    /// `fmi3GetIntervalDecimal` of the clocks `clocks`: their intervals now.
    fn get_interval_decimal(&mut self, clocks: &[u32], intervals: &mut [f64]) -> Status;
    /// `fmi3GetShiftDecimal`: 0 (the clock ticks at the start time and every interval after).
    fn get_shift_decimal(&mut self, clocks: &[u32], shifts: &mut [f64]) -> Status;
    /// The entry guard alone (interface and state, as `like`'s), naming the call `name`: for
    /// the functions a standard's face answers itself.
    fn admit_as(&mut self, like: Function, name: &str) -> Result<(), Status>;
}

impl<S: Model> Component for Instance<S> {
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
                Interface::CoSimulation if S::CO_SIMULATION_TIME_EVENTS => {
                    // The initial event: the model's first time event.
                    this.update_discrete_states_at(this.time)?;
                    State::StepComplete
                }
                Interface::CoSimulation => State::StepComplete,
                Interface::ModelExchange => {
                    this.slave.set_time(this.start_time);
                    State::EventMode
                }
                // The initial event: the importer updates the discrete states, then enters Step Mode.
                Interface::CoSimulationWithEventMode => State::EventMode,
                Interface::ScheduledExecution => State::ClockActivationMode,
            };
            this.set_state(state);
            Ok(())
        }))
    }

    fn terminate(&mut self) -> Status {
        self.only_enter(Function::Terminate, State::Terminated)
    }

    fn reset(&mut self) -> Status {
        Self::status(self.call(Function::Reset, no_args, |this| {
            this.slave = S::new();
            this.set_state(State::Instantiated);
            (this.start_time, this.stop_time, this.time) = (0.0, None, 0.0);
            (this.next_event, this.step_ended_at_event, this.last_activation) = (None, false, None);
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

    fn get_string(&mut self, vrs: &[u32]) -> Result<&[std::ffi::CString], Status> {
        let result = self.call_for_vrs(Function::GetString, vrs, |this| {
            let mut texts = std::mem::take(&mut this.strings);
            texts.clear();
            for &vr in vrs {
                let var = this.var(vr, VarType::String)?;
                let text = std::ffi::CString::new(var.text(&this.slave)).map_err(|_| {
                    Failure::rejected(format_args!(
                        "variable {} (vr {}) holds a NUL character, which a C string cannot",
                        var.name(),
                        this.reference(vr)
                    ))
                })?;
                texts.push(text);
            }
            this.strings = texts;
            Ok(())
        });
        result.map(|()| self.strings.as_slice())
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

    fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Status {
        self.set_each(Function::SetString, VarType::String, vrs, values, Var::set_text)
    }

    fn get_binary(&mut self, vrs: &[u32]) -> Result<&[Vec<u8>], Status> {
        let result = self.call_for_vrs(Function::GetBinary, vrs, |this| {
            let mut copies = std::mem::take(&mut this.binaries);
            copies.resize_with(vrs.len(), Vec::new);
            for (copy, &vr) in copies.iter_mut().zip(vrs) {
                let var = this.var(vr, VarType::Binary)?;
                copy.clear();
                copy.extend_from_slice(var.bytes(&this.slave));
            }
            this.binaries = copies;
            Ok(())
        });
        result.map(|()| &self.binaries[..vrs.len()])
    }

    fn set_binary(&mut self, vrs: &[u32], values: &[&[u8]]) -> Status {
        self.set_each(Function::SetBinary, VarType::Binary, vrs, values, Var::set_bytes)
    }

    fn get_typed(&mut self, vrs: &[u32], values: TypedMut<'_>) -> Status {
        self.get_typed_values(vrs, values)
    }

    fn set_typed(&mut self, vrs: &[u32], values: Typed<'_>) -> Status {
        self.set_typed_values(vrs, values)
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
            |this| match kind {
                StatusKind::Terminated => Ok(this.slave.terminated()),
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

    fn model_terminated(&self) -> bool {
        self.slave.terminated()
    }

    fn has_arrays(&self) -> bool {
        const { crate::var::has_arrays(S::VARIABLES) }
    }

    fn time_declared(&self) -> bool {
        const { crate::var::declares_time(S::VARIABLES) }
    }

    fn sizes(&self) -> (usize, usize) {
        (self.slave.continuous_state_count(), S::EVENT_INDICATORS.len())
    }

    fn interface(&self) -> Interface {
        Instance::interface(self)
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
                this.set_event_time(fmi.next_event);
                this.step_ended_at_event = false;
                // An FMI 2.0 state keeps no event time: learn it again from the model.
                let running = matches!(fmi.state, State::StepComplete | State::StepFailed);
                if S::CO_SIMULATION_TIME_EVENTS && this.interface() == Interface::CoSimulation && running {
                    this.update_discrete_states_at(this.time)?;
                }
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
        let size_function = Function::SerializedFmuStateSize.c_name_in(self.standard);
        Self::status(self.call(Function::SerializeFmuState, args, |_| {
            store::with(handle, |bytes| match out.get_mut(..bytes.len()) {
                Some(head) => {
                    head.copy_from_slice(bytes);
                    Ok(())
                }
                None => Err(format!(
                    "size {} is smaller than the serialized state ({} bytes, from {size_function})",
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

    fn step_ended_at_event(&self) -> bool {
        self.step_ended_at_event
    }

    fn enter_step_mode(&mut self) -> Status {
        self.only_enter(Function::EnterStepMode, State::StepComplete)
    }

    fn enter_configuration_mode(&mut self) -> Status {
        Self::status(self.call(Function::EnterConfigurationMode, no_args, |this| {
            if !const { crate::var::has_structural_parameters(S::VARIABLES) } {
                return Err(Failure::rejected("not supported (this FMU has no structural parameters)"));
            }
            this.set_state(State::ConfigurationMode);
            Ok(())
        }))
    }

    fn exit_configuration_mode(&mut self) -> Status {
        self.only_enter(Function::ExitConfigurationMode, State::Instantiated)
    }

    fn activate_model_partition(&mut self, clock: u32, time: f64) -> Status {
        let args = |w: &mut fmt::Formatter<'_>| write!(w, "clockReference={clock}, activationTime={time}");
        Self::status(self.call(Function::ActivateModelPartition, args, |this| {
            this.check_clock(clock)?;
            if !(time.is_finite() && time >= this.time) {
                return Err(Failure::rejected(format_args!(
                    "activationTime must be finite and not before the previous activation ({}), got {time}",
                    this.time
                )));
            }
            // A clock ticks at most once per instant: a second activation at the same
            // time would take a second sample there.
            if this.last_activation == Some(time) {
                return Err(Failure::rejected(format_args!(
                    "the clock was already activated at {time}: one activation per time instant"
                )));
            }
            this.slave.tick(time).map_err(|e| Failure::model(e.0))?;
            (this.time, this.last_activation) = (time, Some(time));
            Ok(())
        }))
    }

    fn get_interval_decimal(&mut self, clocks: &[u32], intervals: &mut [f64]) -> Status {
        self.clock_values(Function::GetIntervalDecimal, clocks, intervals, S::clock_interval)
    }

    fn get_shift_decimal(&mut self, clocks: &[u32], shifts: &mut [f64]) -> Status {
        self.clock_values(Function::GetShiftDecimal, clocks, shifts, |_| 0.0)
    }

    fn admit_as(&mut self, like: Function, name: &str) -> Result<(), Status> {
        Instance::admit_as(self, like, name)
    }
}

impl<S: Model> Instance<S> {
    /// Call `f`, which only moves the instance to state `to`.
    fn only_enter(&mut self, f: Function, to: State) -> Status {
        Self::status(self.call(f, no_args, |this| {
            this.set_state(to);
            Ok(())
        }))
    }

    /// A set of Strings or Binaries (`t`), all or nothing: every value reference is checked to
    /// be a settable `t` before `write` writes any.
    fn set_each<T: ?Sized>(
        &mut self,
        f: Function,
        t: VarType,
        vrs: &[u32],
        values: &[&T],
        write: fn(&Var<S>, &mut S, &T),
    ) -> Status {
        Self::status(self.call_for_vrs(f, vrs, |this| {
            check_lengths(vrs.len(), values.len())?;
            for &vr in vrs {
                let var = this.var(vr, t)?;
                this.check_settable(var, vr)?;
            }
            for (&vr, value) in vrs.iter().zip(values) {
                write(&S::VARIABLES[vr as usize], &mut this.slave, value);
            }
            Ok(())
        }))
    }

    /// What the clock getters share: every value reference is the clock, then `value` for each.
    fn clock_values(&mut self, f: Function, clocks: &[u32], out: &mut [f64], value: fn(&S) -> f64) -> Status {
        let args = |w: &mut fmt::Formatter<'_>| write!(w, "nValueReferences={}", clocks.len());
        Self::status(self.call(f, args, |this| {
            check_lengths(clocks.len(), out.len())?;
            for &clock in clocks {
                this.check_clock(clock)?;
            }
            out.fill(value(&this.slave));
            Ok(())
        }))
    }
}
