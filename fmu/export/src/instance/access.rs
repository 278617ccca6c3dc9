//! Variable access: the typed gets and sets, their fast paths and their checks.
use std::fmt;

use super::*;
use crate::var::Scalar;
use crate::vr_access::ByReference;

impl<S: Model> Instance<S> {
    /// The common case of a get in a few instructions per value; the rest: [`Self::get_checked`].
    #[inline(always)]
    pub(super) fn get<T: ByReference + fmt::Debug>(&mut self, f: Function, vrs: &[u32], out: &mut [T]) -> Status {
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
    pub(crate) fn read_quietly<T: ByReference>(&self, f: Function, vr: u32) -> Option<T> {
        if self.is_quiet_and_allowed(f) { self.read_valid(vr) } else { None }
    }

    #[inline(never)]
    pub(super) fn get_many<T: Scalar + fmt::Debug>(&mut self, f: Function, vrs: &[u32], out: &mut [T]) -> Status {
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
    pub(super) fn read_valid<T: ByReference>(&self, vr: u32) -> Option<T> {
        T::read_vr(&self.slave, vr).filter(|v| v.is_valid())
    }

    #[inline(never)]
    pub(super) fn get_checked<T: Scalar + fmt::Debug>(&mut self, f: Function, vrs: &[u32], out: &mut [T]) -> Status {
        Self::status(self.call_for_vrs(f, vrs, |this| {
            if const { crate::var::has_arrays(S::VARIABLES) } {
                return this.get_elements(vrs, out);
            }
            check_lengths(vrs.len(), out.len())?;
            // In state Error values are for debugging only (FMI 2.0.4 §2.1.3) and may be anything.
            let debugging = this.state() == State::Error;
            for (&vr, slot) in vrs.iter().zip(out.iter_mut()) {
                let var = this.var(vr, T::TYPE)?;
                // The type was checked just above, so `read` cannot miss (an Enumeration
                // is read as the type its standard gets it as).
                let value = T::read(&var.access, &this.slave)
                    .or_else(|| var.enumeration_value(&this.slave).and_then(T::from_enumeration));
                let value = value.ok_or_else(|| {
                    Failure::rejected(format_args!(
                        "variable {} (vr {}) cannot be read",
                        var.name(),
                        this.reference(vr)
                    ))
                })?;
                if !debugging && value.reject().is_some() {
                    return Err(overflowed(var.name(), this.reference(vr), format_args!("{value:?}")));
                }
                *slot = value;
            }
            Ok(())
        }))
    }

    /// The common case of a set in a few instructions per value; the rest: [`Self::set_checked`].
    #[inline(always)]
    pub(super) fn set<T: ByReference + fmt::Debug>(&mut self, f: Function, vrs: &[u32], values: &[T]) -> Status {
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
    pub(crate) fn write_quietly<T: ByReference>(&mut self, f: Function, vr: u32, value: T) -> bool {
        // `write_vr` checks the variable's type and whether it may be set now, and writes.
        let state = self.state();
        self.is_quiet_and_allowed(f) && value.is_valid() && T::write_vr(&mut self.slave, state, vr, value)
    }

    #[inline(never)]
    pub(super) fn set_many<T: ByReference + fmt::Debug>(&mut self, f: Function, vrs: &[u32], values: &[T]) -> Status {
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
    pub(crate) fn write_all_quietly<T: ByReference>(&mut self, f: Function, vrs: &[u32], values: &[T]) -> bool {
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
    pub(super) fn may_write<T: Scalar>(&self, vr: u32, value: T) -> bool {
        S::VARIABLES.get(vr as usize).is_some_and(|var| {
            var.var_type() == T::TYPE
                && var.is_settable_now(self.state())
                && value.is_valid()
                && !var.is_bounded()
                && !var.is_array()
        })
    }

    /// Validates every value reference and value before writing any of them.
    #[inline(never)]
    pub(super) fn set_checked<T: Scalar + fmt::Debug>(&mut self, f: Function, vrs: &[u32], values: &[T]) -> Status {
        Self::status(self.call_for_vrs(f, vrs, |this| {
            if const { crate::var::has_arrays(S::VARIABLES) } {
                return this.set_elements(vrs, values);
            }
            check_lengths(vrs.len(), values.len())?;
            for (&vr, &value) in vrs.iter().zip(values) {
                let var = this.var(vr, T::TYPE)?;
                this.check_settable(var, vr)?;
                this.check_value(var, vr, value)?;
            }
            // All checked: write without allocating (this is on every step's path).
            for (&vr, &value) in vrs.iter().zip(values) {
                let var = &S::VARIABLES[vr as usize];
                if !T::write(&var.access, &mut this.slave, value) {
                    value.to_enumeration().map(|v| var.set_enumeration_value(&mut this.slave, v));
                }
            }
            Ok(())
        }))
    }

    /// Why `value` cannot be `var`'s: not finite, out of its range, not one of its items.
    fn check_value<T: Scalar + fmt::Debug>(&self, var: &Var<S>, vr: u32, value: T) -> Outcome {
        let (name, vr) = (var.name(), self.reference(vr));
        if let Some(why) = value.reject() {
            return Err(Failure::rejected(format_args!("variable {name} (vr {vr}): {why}, got {value:?}")));
        }
        if let Some(why) = value.number().and_then(|v| var.out_of_range(v)) {
            return Err(Failure::rejected(format_args!("variable {name} (vr {vr}): {why}")));
        }
        if let Some(of) = var.enumeration_type() {
            if !value.to_enumeration().is_some_and(|v| of.has(v)) {
                return Err(Failure::rejected(format_args!(
                    "variable {name} (vr {vr}): {value:?} is not an item of {}",
                    of.name
                )));
            }
        }
        Ok(())
    }

    /// The values' count of `vrs` with arrays: each scalar one, each array its element count
    /// now; every value reference checked to be a `T`.
    fn element_counts<T: Scalar>(&self, vrs: &[u32]) -> Outcome<usize> {
        let mut total = 0;
        for &vr in vrs {
            let var = self.var(vr, T::TYPE)?;
            total += var.element_count(S::VARIABLES, &self.slave).map_err(Failure::model)?;
        }
        Ok(total)
    }

    /// A get of a model with arrays: `out` holds each variable's values in turn, an array's
    /// elements in row-major order (FMI 3.0 §2.2.6.1).
    fn get_elements<T: Scalar + fmt::Debug>(&mut self, vrs: &[u32], out: &mut [T]) -> Outcome {
        let total = self.element_counts::<T>(vrs)?;
        if total != out.len() {
            return Err(count_mismatch(out.len(), total));
        }
        let debugging = self.state() == State::Error;
        let mut at = 0;
        for &vr in vrs {
            let var = self.var(vr, T::TYPE)?;
            let unreadable = || {
                Failure::rejected(format_args!("variable {} (vr {}) cannot be read", var.name(), self.reference(vr)))
            };
            let n = if let Some(elements) = T::read_array(&var.access, &self.slave) {
                out[at..at + elements.len()].copy_from_slice(elements);
                elements.len()
            } else {
                let value = T::read(&var.access, &self.slave)
                    .or_else(|| var.enumeration_value(&self.slave).and_then(T::from_enumeration));
                out[at] = value.ok_or_else(unreadable)?;
                1
            };
            if let Some(bad) = out[at..at + n].iter().find(|v| !debugging && v.reject().is_some()) {
                return Err(overflowed(var.name(), self.reference(vr), format_args!("{bad:?}")));
            }
            at += n;
        }
        Ok(())
    }

    /// A set of a model with arrays, laid out as [`Self::get_elements`]: everything checked
    /// before anything is written.
    fn set_elements<T: Scalar + fmt::Debug>(&mut self, vrs: &[u32], values: &[T]) -> Outcome {
        let total = self.element_counts::<T>(vrs)?;
        if total != values.len() {
            return Err(count_mismatch(values.len(), total));
        }
        let mut at = 0;
        for &vr in vrs {
            let var = self.var(vr, T::TYPE)?;
            self.check_settable(var, vr)?;
            let n = var.element_count(S::VARIABLES, &self.slave).map_err(Failure::model)?;
            for &value in &values[at..at + n] {
                self.check_value(var, vr, value)?;
            }
            at += n;
        }
        let mut at = 0;
        for &vr in vrs {
            let var = &S::VARIABLES[vr as usize];
            let n = var.element_count(S::VARIABLES, &self.slave).map_err(Failure::model)?;
            let elements = &values[at..at + n];
            if var.is_array() {
                T::write_array(&var.access, &mut self.slave, elements);
            } else if !T::write(&var.access, &mut self.slave, elements[0]) {
                elements[0].to_enumeration().map(|v| var.set_enumeration_value(&mut self.slave, v));
            }
            at += n;
        }
        Ok(())
    }
}
