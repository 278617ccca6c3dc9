//! One variable of a slave's table got or set by its value reference: the one-value fast paths
//! of the calls.
//!
//! Through the table for every type, but a Real through `fast_access`'s constants. Apart from
//! `var` (the table, which knows nothing of a slave) because it needs [`Model`], whose
//! `VARIABLES` is a constant here, and `model` uses `var`.

use crate::calls::State;
use crate::fast_access;
use crate::model::Model;
use crate::numeric_types::with_fmi3_numeric_types;
use crate::var::{CBool, Scalar};

/// A [`Scalar`] got and set by value reference on a slave of type `S`.
pub(crate) trait ByReference: Scalar {
    /// Variable `vr` of slave `S` if it has this type (the calls' fast paths).
    #[inline(always)]
    fn read_vr<S: Model>(slave: &S, vr: u32) -> Option<Self> {
        S::VARIABLES.get(vr as usize).and_then(|var| Self::read(&var.access, slave))
    }
    /// Writes variable `vr` of slave `S` if it has this type and may be set in `state`;
    /// whether it did. The value itself is checked by the caller.
    #[inline(always)]
    fn write_vr<S: Model>(slave: &mut S, state: State, vr: u32, value: Self) -> bool {
        match S::VARIABLES.get(vr as usize) {
            Some(var)
                if var.var_type() == Self::TYPE
                    && var.is_settable_now(state)
                    && !var.is_bounded()
                    && !var.is_array() =>
            {
                Self::write(&var.access, slave, value)
            }
            _ => false,
        }
    }
}

impl ByReference for f64 {
    /// With the accessor known at compile time for the first 64 variables (`fast_access`).
    #[inline(always)]
    fn read_vr<S: Model>(slave: &S, vr: u32) -> Option<Self> {
        fast_access::read_real(slave, vr).or_else(|| {
            S::VARIABLES.get(vr as usize).filter(|_| vr >= 64).and_then(|var| Self::read(&var.access, slave))
        })
    }
    #[inline(always)]
    fn write_vr<S: Model>(slave: &mut S, state: State, vr: u32, value: Self) -> bool {
        fast_access::write_real(slave, state, vr, value)
    }
}

impl ByReference for i32 {}

impl ByReference for CBool {}

macro_rules! by_reference_through_the_table {
    ($(($variant:ident, $t:ty, $($rest:tt)*)),* $(,)?) => {
        $(impl ByReference for $t {})*
    };
}
with_fmi3_numeric_types!(by_reference_through_the_table);
