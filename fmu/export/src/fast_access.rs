//! One Real variable read or written with its accessor known at compile time: the hot path of
//! `fmi2GetReal`/`fmi2SetReal` with one value.
//!
//! The table's accessors are function pointers; called through the table, each get or set is an
//! indirect call, and the call makes the caller save its registers. Here a `match` on the value
//! reference has one arm per index, and each arm reads its variable's accessor, type and
//! settable states out of the slave's constant table in a `const` block: a constant function,
//! so the compiler inlines the closure into a jump table. The first 64 variables go this way,
//! as far as a stepping loop reads or sets them at every step (outputs, inputs, tunable
//! parameters); the rest, and anything the constants rule out, through the table as before.
//! For a get or set with no call in any arm, the whole fast path is leaf code.

use crate::calls::{Function, State};
use crate::model::Model;
use crate::var::{Access, Var, Variability};

/// Variable `i`'s Real getter, if it is a Real variable that changes while the model runs
/// (continuous or discrete: what a loop reads at every step). Constants and parameters, read a
/// few times, go through the table: their getters may compute (the ADRC's calculated gains
/// call `pow`), and a call in any arm of the `match` would make every get save registers.
const fn real_getter<S>(vars: &[Var<S>], i: usize) -> Option<fn(&S) -> f64> {
    if i >= vars.len() || !matches!(vars[i].get_variability(), Variability::Continuous | Variability::Discrete) {
        return None;
    }
    match vars[i].access {
        Access::Real { get, .. } => Some(get),
        _ => None,
    }
}

/// A Real setter and the states it may be called in (bits of [`State::bit`]).
type Setter<S> = (fn(&mut S, f64), u16);

/// The states after initialization that `fmi2SetReal` is allowed in: the ones a stepping loop
/// sets its variables in (Step Complete, Event Mode, Continuous-Time Mode, Clock Activation Mode).
const WHILE_STEPPING: u16 = Function::SetReal.allowed_states()
    & !(State::Instantiated.bit() | State::ConfigurationMode.bit() | State::InitializationMode.bit());

/// Variable `i`'s Real setter and the states it may be set in, if it is a Real that may be set
/// after initialization: inputs and tunable parameters, which a loop sets at every step. A
/// fixed parameter is set a few times before initialization and goes through the table: its
/// setter may compute (the plant's matrices), and a call in any arm of the `match` would make
/// every set save registers.
const fn real_setter<S>(vars: &[Var<S>], i: usize) -> Option<Setter<S>> {
    // A bounded variable's value is checked against its range, on the table's path.
    if i >= vars.len() || vars[i].settable_states() & WHILE_STEPPING == 0 || vars[i].is_bounded() {
        return None;
    }
    match vars[i].access {
        Access::Real { set: Some(set), .. } => Some((set, vars[i].settable_states())),
        _ => None,
    }
}

#[inline(always)]
#[expect(clippy::manual_map, reason = "`Option::map` may stay a call when the accessor is large")]
fn read_at<S: Model, const I: usize>(slave: &S) -> Option<f64> {
    match const { real_getter(S::VARIABLES, I) } {
        Some(get) => Some(get(slave)),
        None => None,
    }
}

#[inline(always)]
fn write_at<S: Model, const I: usize>(slave: &mut S, state: State, value: f64) -> bool {
    let set = const { real_setter(S::VARIABLES, I) };
    match set {
        Some((set, states)) if states & state.bit() != 0 => {
            set(slave, value);
            true
        }
        _ => false,
    }
}

/// Calls `$at::<S, vr>($args)` for `vr` in 0..64 (each arm with its index as a constant), else
/// `$otherwise`.
macro_rules! by_index {
    ($vr:expr, $at:ident, $args:tt, $otherwise:expr) => {
        by_index!(@arms $vr, $at, $args, $otherwise,
            0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31
            32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63)
    };
    (@arms $vr:expr, $at:ident, $args:tt, $otherwise:expr, $($i:literal)*) => {
        match $vr {
            $($i => $at::<S, $i> $args,)*
            _ => $otherwise,
        }
    };
}

/// The Real variable `vr`, if it is one of the first 64 and Real; `None` otherwise (the caller
/// then takes the table's path, which also says why).
#[inline(always)]
pub(crate) fn read_real<S: Model>(slave: &S, vr: u32) -> Option<f64> {
    by_index!(vr, read_at, (slave), None)
}

/// Writes the Real variable `vr` if it is one of the first 64, a Real settable after
/// initialization ([`real_setter`]), and may be set in `state`; whether it did (the value is
/// checked by the caller).
#[inline(always)]
pub(crate) fn write_real<S: Model>(slave: &mut S, state: State, vr: u32, value: f64) -> bool {
    by_index!(vr, write_at, (slave, state, value), false)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ffi::testing::Toy;
    use crate::var::VarType;

    /// Through the constants, every variable a loop reads or sets at every step reads and writes
    /// as through the table; the others (Toy's fixed `k`, and tunable `g` for reading, bounded
    /// `w` for writing) are left to the table.
    #[test]
    fn while_stepping_is_the_states_after_initialization_that_allow_set_real() {
        let states = [State::StepComplete, State::EventMode, State::ContinuousTimeMode, State::ClockActivationMode];
        assert_eq!(WHILE_STEPPING, states.iter().fold(0, |bits, s| bits | s.bit()));
    }

    #[test]
    fn the_constant_path_agrees_with_the_table() {
        let mut toy = Toy::new();
        let through_table = |toy: &Toy, vr: u32| {
            Toy::VARIABLES.get(vr as usize).and_then(|v| <f64 as crate::var::Scalar>::read(&v.access, toy))
        };
        for (vr, var) in Toy::VARIABLES.iter().enumerate().chain([(99, &Toy::VARIABLES[0])]) {
            let vr = vr as u32;
            let changes = matches!(var.get_variability(), Variability::Continuous | Variability::Discrete);
            let table = through_table(&toy, vr).filter(|_| changes);
            assert_eq!(read_real(&toy, vr), table, "{}", var.name());
            for state in State::ALL {
                let may = Toy::VARIABLES.get(vr as usize).is_some_and(|v| {
                    v.var_type() == VarType::Real
                        && v.is_settable_now(state)
                        && v.settable_states() & WHILE_STEPPING != 0
                        && !v.is_bounded()
                });
                assert_eq!(write_real(&mut toy, state, vr, 0.25), may, "{} in {state:?}", var.name());
                if may {
                    assert_eq!(through_table(&toy, vr), Some(0.25));
                }
            }
        }
    }
}
