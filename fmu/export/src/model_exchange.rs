//! The Model Exchange half of an instance: event and continuous-time modes, states,
//! derivatives, event indicators; and the directional derivatives both interfaces share.
//! Everything else (the entry guard, logging, variable access, FMU state) is the shared
//! instance of [`crate::instance`].
#![allow(
    clippy::result_large_err,
    reason = "a Failure carries its message inline, so a rejected call allocates nothing; it is only moved on error paths"
)]

use std::fmt;

use crate::Causality;
use crate::calls::{Function, Standard, State, Status};
use crate::instance::{Failure, Instance, no_args};
use crate::model::Model;

/// The Model Exchange calls of an instance behind the C ABI (slave type erased).
pub trait ModelExchangeCalls {
    fn enter_event_mode(&mut self) -> Status;
    /// `fmi2NewDiscreteStates`: the next time event, if any, and whether a state changed.
    fn new_discrete_states(&mut self) -> Result<EventUpdate, Status>;
    fn enter_continuous_time_mode(&mut self) -> Status;
    fn completed_integrator_step(&mut self) -> Status;
    fn set_time(&mut self, time: f64) -> Status;
    fn set_continuous_states(&mut self, x: &[f64]) -> Status;
    fn get_derivatives(&mut self, dx: &mut [f64]) -> Status;
    fn get_event_indicators(&mut self, z: &mut [f64]) -> Status;
    fn get_continuous_states(&mut self, x: &mut [f64]) -> Status;
    fn get_nominals_of_continuous_states(&mut self, x: &mut [f64]) -> Status;
    /// The directional derivative (`fmi2GetDirectionalDerivative`, both interfaces, and FMI 3.0's)
    /// or FMI 3.0's adjoint one, as `kind` says, from the same partial derivatives.
    fn get_derivative(
        &mut self,
        kind: Derivative,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Status;
}

/// Which product of the partial derivatives `J` a derivative call asks for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Derivative {
    /// `dv_unknown = J dv_known`: the seed has one entry per known, the result one per unknown.
    Directional,
    /// `sensitivity = seed^T J`: the seed has one entry per unknown, the result one per known.
    Adjoint,
}

impl Derivative {
    /// The function the call is checked and logged as.
    pub fn function(self) -> Function {
        match self {
            Self::Directional => Function::GetDirectionalDerivative,
            Self::Adjoint => Function::GetAdjointDerivative,
        }
    }
}

/// What an event iteration tells the importer (one iteration always suffices here).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EventUpdate {
    pub next_event: Option<f64>,
    /// `valuesOfContinuousStatesChanged`: a mode switch moved a state.
    pub states_changed: bool,
    /// `terminateSimulation`: the model ended the simulation ([`crate::Model::terminated`]).
    pub terminate: bool,
}

fn expect_len(what: &str, given: usize, expected: usize) -> Result<(), Failure> {
    if given == expected {
        Ok(())
    } else {
        Err(Failure::rejected(format_args!("{what} has {given} elements, but this model has {expected}")))
    }
}

impl<S: Model> Instance<S> {
    /// The shape every array getter of Model Exchange shares: check the length the model
    /// declares (`n` names it in the logged call: `nx` or `ni`), then let the slave fill it.
    fn fill(
        &mut self,
        f: Function,
        (what, n): (&str, &str),
        out: &mut [f64],
        expected: usize,
        read: fn(&S, &mut [f64]),
    ) -> Status {
        let len = out.len();
        Self::status(self.call(
            f,
            |w| write!(w, "{n}={len}"),
            |this| {
                expect_len(what, out.len(), expected)?;
                read(&this.slave, out);
                Ok(())
            },
        ))
    }
}

impl<S: Model> ModelExchangeCalls for Instance<S> {
    fn enter_event_mode(&mut self) -> Status {
        Self::status(self.call(Function::EnterEventMode, no_args, |this| {
            this.set_state(State::EventMode);
            Ok(())
        }))
    }

    fn new_discrete_states(&mut self) -> Result<EventUpdate, Status> {
        self.call(Function::NewDiscreteStates, no_args, |this| {
            let next = this.slave.update_discrete_states(this.time).map_err(|e| Failure::model(e.0))?;
            this.next_event = next.filter(|&t| t.is_finite());
            let states_changed = this.slave.settle_modes().map_err(|e| Failure::model(e.0))?;
            Ok(EventUpdate { next_event: this.next_event, states_changed, terminate: this.slave.terminated() })
        })
    }

    fn enter_continuous_time_mode(&mut self) -> Status {
        Self::status(self.call(Function::EnterContinuousTimeMode, no_args, |this| {
            this.set_state(State::ContinuousTimeMode);
            Ok(())
        }))
    }

    fn completed_integrator_step(&mut self) -> Status {
        // No step events: nothing to do, and the master need not enter Event Mode.
        Self::status(self.call(Function::CompletedIntegratorStep, no_args, |_| Ok(())))
    }

    fn set_time(&mut self, time: f64) -> Status {
        Self::status(self.call(
            Function::SetTime,
            |w| write!(w, "time={time}"),
            |this| {
                if !time.is_finite() {
                    return Err(Failure::rejected(format_args!("time must be finite, got {time}")));
                }
                // FMI 3.0: time never goes before the start time. (FMI 2.0 is silent on it,
                // and its FMUs stay as they are.)
                if this.standard == Standard::Fmi3 && time < this.start_time {
                    return Err(Failure::rejected(format_args!(
                        "time {time} is before the start time {}",
                        this.start_time
                    )));
                }
                this.time = time;
                this.slave.set_time(time);
                Ok(())
            },
        ))
    }

    fn set_continuous_states(&mut self, x: &[f64]) -> Status {
        Self::status(self.call(
            Function::SetContinuousStates,
            |w| write!(w, "nx={}", x.len()),
            |this| {
                expect_len("x", x.len(), this.slave.continuous_state_count())?;
                if let Some(i) = x.iter().position(|v| !v.is_finite()) {
                    // Named by its variable where each state is one (an array's are elements).
                    let name = S::CONTINUOUS_STATES.get(i).filter(|_| x.len() == S::CONTINUOUS_STATES.len());
                    let name = name.map_or("", |s| s.0);
                    return Err(Failure::rejected(format_args!("state {name} (x[{i}]) must be finite, got {}", x[i])));
                }
                this.slave.set_continuous_states(x);
                Ok(())
            },
        ))
    }

    fn get_derivatives(&mut self, dx: &mut [f64]) -> Status {
        let n = self.slave.continuous_state_count();
        self.fill(Function::GetDerivatives, ("derivatives", "nx"), dx, n, S::derivatives)
    }

    fn get_event_indicators(&mut self, z: &mut [f64]) -> Status {
        let n = S::EVENT_INDICATORS.len();
        self.fill(Function::GetEventIndicators, ("eventIndicators", "ni"), z, n, event_indicators::<S>)
    }

    fn get_continuous_states(&mut self, x: &mut [f64]) -> Status {
        let n = self.slave.continuous_state_count();
        self.fill(Function::GetContinuousStates, ("x", "nx"), x, n, S::continuous_states)
    }

    fn get_nominals_of_continuous_states(&mut self, x: &mut [f64]) -> Status {
        let n = self.slave.continuous_state_count();
        self.fill(Function::GetNominalsOfContinuousStates, ("x_nominal", "nx"), x, n, S::nominals)
    }

    fn get_derivative(
        &mut self,
        kind: Derivative,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Status {
        self.partial_derivatives(kind, unknowns, knowns, seed, out.len(), |j| match kind {
            Derivative::Directional => {
                for (out, &u) in out.iter_mut().zip(unknowns) {
                    *out = knowns.iter().zip(seed).map(|(&k, &dv)| j(u, k) * dv).sum();
                }
            }
            Derivative::Adjoint => {
                for (out, &k) in out.iter_mut().zip(knowns) {
                    *out = unknowns.iter().zip(seed).map(|(&u, &s)| s * j(u, k)).sum();
                }
            }
        })
    }
}

/// The values of the event indicators' variables (checked by the model description's
/// generation to be Reals of the table).
fn event_indicators<S: Model>(slave: &S, z: &mut [f64]) {
    for (out, name) in z.iter_mut().zip(S::EVENT_INDICATORS) {
        let value = S::VARIABLES.iter().find(|v| v.name() == *name).map(|v| v.value(slave));
        *out = match value {
            Some(crate::fmu_state::format::Value::Real(v)) => v,
            _ => f64::NAN,
        };
    }
}

impl<S: Model> Instance<S> {
    /// What the directional and the adjoint derivative share: every check (capability,
    /// lengths, finite seed, the interface's knowns and unknowns, every partial defined) before
    /// `write` gets the partial derivatives `j(unknown, known)`.
    fn partial_derivatives(
        &mut self,
        kind: Derivative,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out_len: usize,
        write: impl FnOnce(&dyn Fn(u32, u32) -> f64),
    ) -> Status {
        // The arguments as the messages name them (the directional derivative's by FMI 2.0), and
        // the count each must have.
        let ((seed_name, seed_of), (out_name, out_of)) = match kind {
            Derivative::Directional => (("dvKnown", knowns.len()), ("dvUnknown", unknowns.len())),
            Derivative::Adjoint => (("seed", unknowns.len()), ("sensitivity", knowns.len())),
        };
        let f = kind.function();
        let args = |w: &mut fmt::Formatter<'_>| write!(w, "nUnknown={}, nKnown={}", unknowns.len(), knowns.len());
        Self::status(self.call(f, args, |this| {
            if !S::PROVIDES_DIRECTIONAL_DERIVATIVE {
                return Err(Failure::rejected(format_args!("not supported ({})", f.missing_capability())));
            }
            expect_len(seed_name, seed.len(), seed_of)?;
            expect_len(out_name, out_len, out_of)?;
            if let Some(j) = seed.iter().position(|v| !v.is_finite()) {
                return Err(Failure::rejected(format_args!("{seed_name}[{j}] must be finite, got {}", seed[j])));
            }
            // In Co-Simulation the knowns are the inputs and the unknowns the outputs (FMI 2.0.4
            // §4.2.1); Model Exchange adds the states and their derivatives.
            if this.interface().is_co_simulation() {
                let causality = |vr: u32| S::VARIABLES.get(vr as usize).map(|v| v.causality());
                if let Some(&k) = knowns.iter().find(|&&k| causality(k) != Some(Causality::Input)) {
                    return Err(Failure::rejected(format_args!(
                        "vr {} is not an input: in Co-Simulation the knowns are inputs",
                        this.reference(k)
                    )));
                }
                if let Some(&u) = unknowns.iter().find(|&&u| causality(u) != Some(Causality::Output)) {
                    return Err(Failure::rejected(format_args!(
                        "vr {} is not an output: in Co-Simulation the unknowns are outputs",
                        this.reference(u)
                    )));
                }
            }
            // Everything checked before anything is written.
            for &u in unknowns {
                for &k in knowns {
                    if this.slave.partial_derivative(u, k).is_none() {
                        let name = |vr: u32| S::VARIABLES.get(vr as usize).map_or("(none)", |v| v.name());
                        return Err(Failure::rejected(format_args!(
                            "no derivative of vr {} ({}) with respect to vr {} ({}): the unknowns must be outputs \
                             or state derivatives, the knowns inputs or states",
                            this.reference(u),
                            name(u),
                            this.reference(k),
                            name(k)
                        )));
                    }
                }
            }
            let slave = &this.slave;
            write(&|u, k| slave.partial_derivative(u, k).unwrap_or(0.0));
            Ok(())
        }))
    }
}
