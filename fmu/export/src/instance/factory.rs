//! [`Factory`]: checks a GUID or instantiation token and creates instances of one slave type.
use std::fmt;

use super::*;
use crate::model::{guid, instantiation_token, scheduled_instantiation_token};

/// The GUID (FMI 2.0) or instantiation token (FMI 3.0) of slave `S`.
pub(super) fn token<S: Model>(standard: Standard) -> String {
    match standard {
        Standard::Fmi2 => guid::<S>(),
        Standard::Fmi3 => instantiation_token::<S>(),
    }
}

/// Creates instances of one slave type; `export_fmu!` provides the one for the FMU.
pub trait Factory: Sync {
    /// The GUID (FMI 2.0) or the instantiation token (FMI 3.0).
    fn token(&self, standard: Standard) -> String;
    /// Checks the GUID or token and the interface and creates a fresh instance in state
    /// Instantiated.
    fn instantiate(&self, standard: Standard, token: &str, interface: Interface, logger: Logger) -> Instantiation;
}

/// What [`Factory::instantiate`] gives: the instance, or the logger back with why there is none.
pub type Instantiation = Result<Box<dyn Component>, (Logger, String)>;

/// The [`Factory`] of slave type `S`.
pub struct FactoryOf<S>(std::marker::PhantomData<fn() -> S>);

impl<S> FactoryOf<S> {
    /// The factory, as a constant so that `export_fmu!` can put it in a `static`.
    pub const NEW: Self = Self(std::marker::PhantomData);
}

impl<S> fmt::Debug for FactoryOf<S> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("FactoryOf")
    }
}

impl<S: Model> Factory for FactoryOf<S> {
    fn token(&self, standard: Standard) -> String {
        token::<S>(standard)
    }

    fn instantiate(&self, standard: Standard, token: &str, interface: Interface, logger: Logger) -> Instantiation {
        if standard == Standard::Fmi2 && !S::FMI2 {
            return Err((logger, format!("{} is an FMI 3.0 model only: it has no FMI 2.0 interface", S::MODEL_NAME)));
        }
        let expected = self.token(standard);
        // FMI 3.0: the token of the description with the clock, for a model with one (hashed
        // only when the token is not the plain one).
        let scheduled = token != expected
            && standard == Standard::Fmi3
            && S::SAMPLE_CLOCK.is_some()
            && token == scheduled_instantiation_token::<S>();
        if token != expected && !scheduled {
            return Err((
                logger,
                match standard {
                    Standard::Fmi2 => format!("Wrong GUID {token}. Expected {expected}."),
                    Standard::Fmi3 => format!("Wrong instantiationToken {token}. Expected {expected}."),
                },
            ));
        }
        if interface == Interface::ScheduledExecution && S::SAMPLE_CLOCK.is_none() {
            return Err((logger, "Scheduled Execution is not supported: this model has no clock".into()));
        }
        if interface == Interface::ScheduledExecution && !scheduled {
            return Err((
                logger,
                "Scheduled Execution is offered by this model's description with the clock (the FMU in fmi3/scheduled/); \
                 this instantiationToken is the clock-free description's"
                    .into(),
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
