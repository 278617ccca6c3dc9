//! The FMI 2.0.4 co-simulation state machine as the host expects it, written from the
//! standard (§4.2.4, "State Machine of Calling Sequence from Master to Model", the table of
//! allowed calls per state with its footnotes), not from any FMU's own table.

use std::fmt;

/// One of the standards' lists as data: an enum of the names in the list, `ALL` in the list's
/// order, the text beside each name by the `fn` named (a state's name, a function's C name),
/// and `Display` by that text.
macro_rules! named_enum {
    (
        $(#[$doc:meta])* pub enum $enum:ident;
        $(#[$fn_doc:meta])* fn $text:ident { $($(#[$variant_doc:meta])* $variant:ident => $name:literal,)+ }
    ) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
        pub enum $enum {
            $($(#[$variant_doc])* $variant,)+
        }

        impl $enum {
            pub const ALL: [$enum; [$(stringify!($variant)),+].len()] = [$(Self::$variant),+];

            $(#[$fn_doc])*
            pub const fn $text(self) -> &'static str {
                match self {
                    $(Self::$variant => $name,)+
                }
            }
        }

        impl fmt::Display for $enum {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(self.$text())
            }
        }
    };
}
#[cfg(feature = "loader")]
pub(crate) use named_enum;

/// `const fn $name(states: &[$state]) -> $bits`: a set of states as the bits of their
/// positions in the list (a `const fn` cannot be generic over the state type).
macro_rules! state_set {
    ($name:ident, $state:ty, $bits:ty) => {
        const fn $name(states: &[$state]) -> $bits {
            let mut m = 0;
            let mut i = 0;
            while i < states.len() {
                m |= 1 << states[i] as $bits;
                i += 1;
            }
            m
        }
    };
}
#[cfg(feature = "loader")]
pub(crate) use state_set;

named_enum! {
    /// States of an FMI 2.0 co-simulation slave (the standard's names). `StartAndEnd` and `Fatal`
    /// have no instance to call, so they are not listed.
    pub enum State;
    /// What the standard's table calls the state.
    fn name {
        Instantiated => "Instantiated",
        InitializationMode => "InitializationMode",
        StepComplete => "StepComplete",
        StepInProgress => "StepInProgress",
        StepFailed => "StepFailed",
        StepCanceled => "StepCanceled",
        Terminated => "Terminated",
        Error => "Error",
    }
}

impl State {
    /// Why a state cannot be reached by a synchronous slave whose `fmi2DoStep` never returns
    /// `fmi2Discard` or `fmi2Pending`; `None` if it can.
    pub const fn unreachable_because(self) -> Option<&'static str> {
        match self {
            Self::StepInProgress => Some("only after fmi2DoStep returned fmi2Pending (canRunAsynchronuously=false)"),
            Self::StepFailed => Some("only after fmi2DoStep returned fmi2Discard, which these FMUs never return"),
            Self::StepCanceled => Some("only after fmi2CancelStep in StepInProgress"),
            _ => None,
        }
    }
}

named_enum! {
    /// Every FMI 2.0 co-simulation function that takes an instance (`fmi2FreeInstance` aside).
    pub enum Function;
    fn c_name {
        SetDebugLogging => "fmi2SetDebugLogging",
        SetupExperiment => "fmi2SetupExperiment",
        EnterInitializationMode => "fmi2EnterInitializationMode",
        ExitInitializationMode => "fmi2ExitInitializationMode",
        Terminate => "fmi2Terminate",
        Reset => "fmi2Reset",
        GetReal => "fmi2GetReal",
        GetInteger => "fmi2GetInteger",
        GetBoolean => "fmi2GetBoolean",
        GetString => "fmi2GetString",
        SetReal => "fmi2SetReal",
        SetInteger => "fmi2SetInteger",
        SetBoolean => "fmi2SetBoolean",
        SetString => "fmi2SetString",
        GetFmuState => "fmi2GetFMUstate",
        SetFmuState => "fmi2SetFMUstate",
        FreeFmuState => "fmi2FreeFMUstate",
        SerializedFmuStateSize => "fmi2SerializedFMUstateSize",
        SerializeFmuState => "fmi2SerializeFMUstate",
        DeSerializeFmuState => "fmi2DeSerializeFMUstate",
        GetDirectionalDerivative => "fmi2GetDirectionalDerivative",
        SetRealInputDerivatives => "fmi2SetRealInputDerivatives",
        GetRealOutputDerivatives => "fmi2GetRealOutputDerivatives",
        DoStep => "fmi2DoStep",
        CancelStep => "fmi2CancelStep",
        GetStatus => "fmi2GetStatus",
        GetRealStatus => "fmi2GetRealStatus",
        GetIntegerStatus => "fmi2GetIntegerStatus",
        GetBooleanStatus => "fmi2GetBooleanStatus",
        GetStringStatus => "fmi2GetStringStatus",
    }
}

use State::*;

state_set!(mask, State, u16);

const ANY: u16 = mask(&State::ALL);
/// Every state but StepInProgress (the columns marked for fmi2Reset, fmi2FreeInstance, and
/// the FMU-state functions).
const ALL_BUT_IN_PROGRESS: u16 = ANY & !mask(&[StepInProgress]);
const GETTERS: u16 = mask(&[InitializationMode, StepComplete, StepFailed, StepCanceled, Terminated, Error]);
const SETTERS: u16 = mask(&[Instantiated, InitializationMode, StepComplete]);
const STATUS: u16 = mask(&[StepComplete, StepInProgress, StepFailed, Terminated]);

impl Function {
    /// The states in which the standard's table marks the function (x or a footnote).
    const fn allowed_mask(self) -> u16 {
        match self {
            Self::SetDebugLogging => ANY,
            Self::SetupExperiment | Self::EnterInitializationMode => mask(&[Instantiated]),
            Self::ExitInitializationMode => mask(&[InitializationMode]),
            Self::Terminate => mask(&[StepComplete, StepFailed]),
            Self::Reset => ALL_BUT_IN_PROGRESS,
            Self::GetReal | Self::GetInteger | Self::GetBoolean | Self::GetString => GETTERS,
            Self::SetReal | Self::SetInteger | Self::SetBoolean | Self::SetString => SETTERS,
            Self::GetFmuState => ALL_BUT_IN_PROGRESS,
            Self::SetFmuState
            | Self::FreeFmuState
            | Self::SerializedFmuStateSize
            | Self::SerializeFmuState
            | Self::DeSerializeFmuState => ALL_BUT_IN_PROGRESS,
            Self::GetDirectionalDerivative => GETTERS,
            Self::SetRealInputDerivatives => SETTERS,
            Self::GetRealOutputDerivatives => mask(&[StepComplete, StepFailed, StepCanceled, Terminated, Error]),
            Self::DoStep => mask(&[StepComplete]),
            Self::CancelStep => mask(&[StepInProgress]),
            Self::GetStatus
            | Self::GetRealStatus
            | Self::GetIntegerStatus
            | Self::GetBooleanStatus
            | Self::GetStringStatus => STATUS,
        }
    }

    pub const fn allowed_in(self, state: State) -> bool {
        self.allowed_mask() & (1 << state as u16) != 0
    }

    /// The footnote of the table cell, if any (which variables, or "debugging only").
    pub const fn footnote(self, state: State) -> Option<u8> {
        use Function as F;
        let get = matches!(self, F::GetReal | F::GetInteger | F::GetBoolean | F::GetString);
        let set = matches!(self, F::SetReal | F::SetInteger | F::SetBoolean | F::SetString);
        // What may still be read after an error or a canceled step (footnote 7; after a
        // failed step, 8): the variables, an FMU state, directional derivatives and (not
        // after a canceled step) output derivatives.
        let read = get || matches!(self, F::GetFmuState | F::GetDirectionalDerivative);
        let output_derivatives = matches!(self, F::GetRealOutputDerivatives);
        match state {
            Instantiated if set => Some(1),
            InitializationMode if get => Some(2),
            InitializationMode if set => Some(3),
            StepComplete if set => Some(6),
            Error if read || output_derivatives => Some(7),
            StepCanceled if read => Some(7),
            StepFailed if read || output_derivatives => Some(8),
            _ => None,
        }
    }

    /// The `fmi2Get*Status` functions: the only ones that may return `fmi2Discard` here
    /// ("fmi2Discard is returned also if the slave is not able to return the required status
    /// information", §2.1.3).
    pub const fn is_status_query(self) -> bool {
        matches!(
            self,
            Self::GetStatus
                | Self::GetRealStatus
                | Self::GetIntegerStatus
                | Self::GetBooleanStatus
                | Self::GetStringStatus
        )
    }

    /// The capability an optional function needs, as (attribute of `<CoSimulation>`, what it
    /// must be). `None` for the functions every FMU implements.
    pub const fn capability(self) -> Option<Capability> {
        Some(match self {
            Self::GetFmuState | Self::SetFmuState | Self::FreeFmuState => Capability::Flag("canGetAndSetFMUstate"),
            Self::SerializedFmuStateSize | Self::SerializeFmuState | Self::DeSerializeFmuState => {
                Capability::Flag("canSerializeFMUstate")
            }
            Self::GetDirectionalDerivative => Capability::Flag("providesDirectionalDerivative"),
            Self::SetRealInputDerivatives => Capability::Flag("canInterpolateInputs"),
            Self::GetRealOutputDerivatives => Capability::OutputDerivatives,
            Self::CancelStep => Capability::Flag("canRunAsynchronuously"),
            _ => return None,
        })
    }

    /// Whether the call runs model code that may fail and leave the instance in state Error
    /// (`fmi2ExitInitializationMode` checks the parameters, `fmi2DoStep` computes).
    pub const fn may_fail_in_model(self) -> bool {
        matches!(self, Self::ExitInitializationMode | Self::DoStep)
    }

    /// The state after a successful call in `state`, for every function but
    /// `fmi2SetFMUstate` (whose result is the state that was saved).
    pub const fn next_state(self, state: State) -> State {
        match self {
            Self::EnterInitializationMode => InitializationMode,
            Self::ExitInitializationMode | Self::DoStep => StepComplete,
            Self::Terminate => Terminated,
            Self::Reset => Instantiated,
            _ => state,
        }
    }
}

/// What an optional function depends on in the model description.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Capability {
    Flag(&'static str),
    /// `maxOutputDerivativeOrder` > 0.
    OutputDerivatives,
}

impl Capability {
    #[cfg(feature = "loader")]
    pub fn holds(self, md: &crate::md::ModelDescription) -> bool {
        match self {
            Self::Flag(name) => md.flag(name),
            Self::OutputDerivatives => md.max_output_derivative_order() > 0,
        }
    }

    pub fn describe(self) -> String {
        match self {
            Self::Flag(name) => format!("{name}=false"),
            Self::OutputDerivatives => "maxOutputDerivativeOrder=0".into(),
        }
    }
}

/// The three calls the host uses to tell the state of an instance without changing it: each
/// passes no variable (`nvr = 0`) or only reads a status, and each is allowed in a different
/// set of states, so which of them are rejected as an illegal call sequence names the state.
pub const PROBES: [Function; 3] = [Function::GetReal, Function::SetReal, Function::GetBooleanStatus];

/// Which of [`PROBES`] the standard allows in `state`.
pub fn probe_signature(state: State) -> [bool; 3] {
    PROBES.map(|f| f.allowed_in(state))
}

/// Whether the [`PROBES`] read `a` and `b` alike (StepFailed and Terminated).
pub fn probes_alike(a: State, b: State) -> bool {
    probe_signature(a) == probe_signature(b)
}

/// The reachable state with this probe signature. StepFailed has the signature of Terminated,
/// so a match is reported as Terminated; where StepFailed can be reached, the host tells the
/// two apart by its own sequence or by a last fmi2Terminate (`drive::tell_step_failed`).
pub fn state_from_probes(signature: [bool; 3]) -> Option<State> {
    [Instantiated, InitializationMode, StepComplete, Terminated, Error]
        .into_iter()
        .find(|&s| probe_signature(s) == signature)
}

/// The FMI 2.0.4 Model Exchange state machine (§3.2.3, "State Machine of Calling Sequence",
/// the table of allowed calls per state with its footnotes), written from the standard like
/// the co-simulation table above.
pub mod me {
    use std::fmt;

    use super::Function;

    named_enum! {
        /// States of an FMI 2.0 Model Exchange instance (the standard's names; StartAndEnd and
        /// Fatal have no instance to call).
        pub enum MeState;
        fn name {
            Instantiated => "Instantiated",
            InitializationMode => "InitializationMode",
            EventMode => "EventMode",
            ContinuousTimeMode => "ContinuousTimeMode",
            Terminated => "Terminated",
            Error => "Error",
        }
    }

    use MeState::*;

    named_enum! {
        /// The ten functions only Model Exchange has.
        pub enum MeFunction;
        fn c_name {
            EnterEventMode => "fmi2EnterEventMode",
            NewDiscreteStates => "fmi2NewDiscreteStates",
            EnterContinuousTimeMode => "fmi2EnterContinuousTimeMode",
            CompletedIntegratorStep => "fmi2CompletedIntegratorStep",
            SetTime => "fmi2SetTime",
            SetContinuousStates => "fmi2SetContinuousStates",
            GetDerivatives => "fmi2GetDerivatives",
            GetEventIndicators => "fmi2GetEventIndicators",
            GetContinuousStates => "fmi2GetContinuousStates",
            GetNominalsOfContinuousStates => "fmi2GetNominalsOfContinuousStates",
        }
    }

    /// Any function that takes an instance (`fmi2FreeInstance` aside), as called on a Model
    /// Exchange instance: the 30 of the co-simulation list (common and co-simulation-only)
    /// and the ten of Model Exchange.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
    pub enum Call {
        Cs(Function),
        Me(MeFunction),
    }

    impl Call {
        pub fn all() -> Vec<Call> {
            Function::ALL.into_iter().map(Call::Cs).chain(MeFunction::ALL.into_iter().map(Call::Me)).collect()
        }

        pub const fn c_name(self) -> &'static str {
            match self {
                Self::Cs(f) => f.c_name(),
                Self::Me(f) => f.c_name(),
            }
        }

        /// Functions of co-simulation only: no Model Exchange state allows them.
        pub const fn is_cs_only(self) -> bool {
            matches!(
                self,
                Self::Cs(
                    Function::SetRealInputDerivatives
                        | Function::GetRealOutputDerivatives
                        | Function::DoStep
                        | Function::CancelStep
                        | Function::GetStatus
                        | Function::GetRealStatus
                        | Function::GetIntegerStatus
                        | Function::GetBooleanStatus
                        | Function::GetStringStatus
                )
            )
        }

        /// The states in which the standard's Model Exchange table marks the function.
        const fn allowed_mask(self) -> u8 {
            state_set!(mask, MeState, u8);
            const ANY: u8 = mask(&MeState::ALL);
            const GETTERS: u8 = mask(&[InitializationMode, EventMode, ContinuousTimeMode, Terminated, Error]);
            use Function as F;
            use MeFunction as M;
            match self {
                Self::Cs(F::SetDebugLogging | F::Reset) => ANY,
                Self::Cs(F::SetupExperiment | F::EnterInitializationMode) => mask(&[Instantiated]),
                Self::Cs(F::ExitInitializationMode) => mask(&[InitializationMode]),
                Self::Cs(F::Terminate) => mask(&[EventMode, ContinuousTimeMode]),
                Self::Cs(F::GetReal | F::GetInteger | F::GetBoolean | F::GetString) => GETTERS,
                Self::Cs(F::SetReal) => mask(&[Instantiated, InitializationMode, EventMode, ContinuousTimeMode]),
                Self::Cs(F::SetInteger | F::SetBoolean | F::SetString) => {
                    mask(&[Instantiated, InitializationMode, EventMode])
                }
                Self::Cs(
                    F::GetFmuState
                    | F::SetFmuState
                    | F::FreeFmuState
                    | F::SerializedFmuStateSize
                    | F::SerializeFmuState
                    | F::DeSerializeFmuState,
                ) => ANY,
                Self::Cs(F::GetDirectionalDerivative) => GETTERS,
                Self::Cs(_) => 0,
                Self::Me(M::EnterEventMode | M::SetTime) => mask(&[EventMode, ContinuousTimeMode]),
                Self::Me(M::NewDiscreteStates | M::EnterContinuousTimeMode) => mask(&[EventMode]),
                Self::Me(M::CompletedIntegratorStep | M::SetContinuousStates) => mask(&[ContinuousTimeMode]),
                Self::Me(M::GetEventIndicators | M::GetContinuousStates) => GETTERS,
                Self::Me(M::GetDerivatives) => mask(&[EventMode, ContinuousTimeMode, Terminated, Error]),
                Self::Me(M::GetNominalsOfContinuousStates) => {
                    mask(&[Instantiated, EventMode, ContinuousTimeMode, Terminated, Error])
                }
            }
        }

        pub const fn allowed_in(self, state: MeState) -> bool {
            self.allowed_mask() & (1 << state as u8) != 0
        }

        /// The footnote of the table cell, if any: 1 (Instantiated: variables with initial
        /// exact or approx), 2 (InitializationMode: outputs, states, state derivatives), 3
        /// (InitializationMode: initial exact or inputs), 4 (EventMode: inputs and tunable
        /// parameters), 5 (ContinuousTimeMode: continuous-time inputs only), 7 (Error: values
        /// for debugging only).
        pub const fn footnote(self, state: MeState) -> Option<u8> {
            use Function as F;
            use MeFunction as M;
            let setter = matches!(self, Self::Cs(F::SetReal | F::SetInteger | F::SetBoolean | F::SetString));
            let getter = matches!(self, Self::Cs(F::GetReal | F::GetInteger | F::GetBoolean | F::GetString));
            let reader = getter
                || matches!(
                    self,
                    Self::Cs(F::GetFmuState | F::GetDirectionalDerivative)
                        | Self::Me(
                            M::GetEventIndicators
                                | M::GetContinuousStates
                                | M::GetDerivatives
                                | M::GetNominalsOfContinuousStates
                        )
                );
            match state {
                Instantiated if setter => Some(1),
                InitializationMode if getter => Some(2),
                InitializationMode if setter => Some(3),
                EventMode if setter => Some(4),
                ContinuousTimeMode if matches!(self, Self::Cs(F::SetReal)) => Some(5),
                Error if reader => Some(7),
                _ => None,
            }
        }

        /// The capability an optional function needs, as a flag of `<ModelExchange>`.
        pub const fn capability(self) -> Option<&'static str> {
            use Function as F;
            match self {
                Self::Cs(F::GetFmuState | F::SetFmuState | F::FreeFmuState) => Some("canGetAndSetFMUstate"),
                Self::Cs(F::SerializedFmuStateSize | F::SerializeFmuState | F::DeSerializeFmuState) => {
                    Some("canSerializeFMUstate")
                }
                Self::Cs(F::GetDirectionalDerivative) => Some("providesDirectionalDerivative"),
                _ => None,
            }
        }

        /// Whether the call runs model code that may fail and leave the instance in Error.
        pub const fn may_fail_in_model(self) -> bool {
            matches!(self, Self::Cs(Function::ExitInitializationMode))
        }

        /// The state after a successful call in `state` (all but `fmi2SetFMUstate`, whose
        /// result is the state saved). `fmi2CompletedIntegratorStep` stays in
        /// ContinuousTimeMode whatever it returns in `enterEventMode` (the importer must then
        /// call `fmi2EnterEventMode`); `fmi2NewDiscreteStates` stays in EventMode.
        pub const fn next_state(self, state: MeState) -> MeState {
            match self {
                Self::Cs(Function::EnterInitializationMode) => InitializationMode,
                Self::Cs(Function::ExitInitializationMode) | Self::Me(MeFunction::EnterEventMode) => EventMode,
                Self::Me(MeFunction::EnterContinuousTimeMode) => ContinuousTimeMode,
                Self::Cs(Function::Terminate) => Terminated,
                Self::Cs(Function::Reset) => Instantiated,
                _ => state,
            }
        }
    }

    impl fmt::Display for Call {
        fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            f.write_str(self.c_name())
        }
    }

    /// The four calls that tell the state of a Model Exchange instance without changing it:
    /// `fmi2GetReal` and `fmi2SetReal` with `nvr = 0`, `fmi2SetContinuousStates` with the
    /// states' current values (read by `fmi2GetContinuousStates` just before), and
    /// `fmi2GetNominalsOfContinuousStates` (arrays of the model's number of states).
    /// (`fmi2SetInteger` with `nvr = 0` would also tell EventMode from ContinuousTimeMode, but
    /// it is itself one of the cells checked, so the probe does not rely on it.)
    pub const PROBES: [Call; 4] = [
        Call::Cs(Function::GetReal),
        Call::Cs(Function::SetReal),
        Call::Me(MeFunction::SetContinuousStates),
        Call::Me(MeFunction::GetNominalsOfContinuousStates),
    ];

    pub fn probe_signature(state: MeState) -> [bool; 4] {
        PROBES.map(|f| f.allowed_in(state))
    }

    /// The state with this probe signature. Terminated and Error have the same marks in
    /// every row of the standard's Model Exchange table (footnote 7 only qualifies the values
    /// read), so no call tells them apart: both read as Terminated here, and
    /// [`indistinguishable`] says so.
    pub fn state_from_probes(signature: [bool; 4]) -> Option<MeState> {
        MeState::ALL.into_iter().find(|&s| probe_signature(s) == signature)
    }

    /// Whether the probe cannot tell `a` from `b`.
    pub fn indistinguishable(a: MeState, b: MeState) -> bool {
        probe_signature(a) == probe_signature(b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_has_the_standards_marks() {
        use Function as F;
        let allowed = |f: F| State::ALL.into_iter().filter(|&s| f.allowed_in(s)).collect::<Vec<_>>();
        assert_eq!(allowed(F::DoStep), [StepComplete]);
        assert_eq!(allowed(F::SetupExperiment), [Instantiated]);
        assert_eq!(allowed(F::ExitInitializationMode), [InitializationMode]);
        assert_eq!(allowed(F::Terminate), [StepComplete, StepFailed]);
        assert_eq!(allowed(F::CancelStep), [StepInProgress]);
        assert_eq!(allowed(F::SetReal), [Instantiated, InitializationMode, StepComplete]);
        assert_eq!(allowed(F::GetRealStatus), [StepComplete, StepInProgress, StepFailed, Terminated]);
        assert_eq!(allowed(F::GetRealOutputDerivatives), [StepComplete, StepFailed, StepCanceled, Terminated, Error]);
        assert!(!F::GetReal.allowed_in(Instantiated) && F::GetReal.allowed_in(Error));
        for f in [F::Reset, F::GetFmuState, F::SetFmuState, F::DeSerializeFmuState] {
            assert!(!f.allowed_in(StepInProgress), "{f}");
            assert!(f.allowed_in(Error) && f.allowed_in(Instantiated), "{f}");
        }
        assert_eq!(allowed(F::SetDebugLogging).len(), State::ALL.len());
    }

    #[test]
    fn footnotes_only_on_marked_cells() {
        for f in Function::ALL {
            for s in State::ALL {
                if f.footnote(s).is_some() {
                    assert!(f.allowed_in(s), "{f} in {s} has a footnote but is not allowed");
                }
            }
        }
        assert_eq!(Function::SetReal.footnote(StepComplete), Some(6));
        assert_eq!(Function::GetFmuState.footnote(Error), Some(7));
    }

    #[test]
    fn probes_tell_every_reachable_state_apart() {
        let reachable: Vec<State> = State::ALL.into_iter().filter(|s| s.unreachable_because().is_none()).collect();
        assert_eq!(reachable, [Instantiated, InitializationMode, StepComplete, Terminated, Error]);
        for s in &reachable {
            assert_eq!(state_from_probes(probe_signature(*s)), Some(*s));
        }
        assert_eq!(state_from_probes(probe_signature(StepFailed)), Some(Terminated));
        assert_eq!(state_from_probes([false, false, false]), None);
    }

    #[test]
    fn the_model_exchange_table_has_the_standards_marks() {
        use Function as F;
        use me::MeState::{self, *};
        use me::{Call, MeFunction as M};
        let allowed = |c: Call| MeState::ALL.into_iter().filter(|&s| c.allowed_in(s)).collect::<Vec<_>>();
        assert_eq!(allowed(Call::Me(M::SetTime)), [EventMode, ContinuousTimeMode]);
        assert_eq!(allowed(Call::Me(M::EnterEventMode)), [EventMode, ContinuousTimeMode]);
        assert_eq!(allowed(Call::Me(M::SetContinuousStates)), [ContinuousTimeMode]);
        assert_eq!(allowed(Call::Me(M::CompletedIntegratorStep)), [ContinuousTimeMode]);
        assert_eq!(allowed(Call::Me(M::NewDiscreteStates)), [EventMode]);
        assert_eq!(allowed(Call::Me(M::EnterContinuousTimeMode)), [EventMode]);
        let getters = [InitializationMode, EventMode, ContinuousTimeMode, Terminated, Error];
        assert_eq!(allowed(Call::Me(M::GetEventIndicators)), getters);
        assert_eq!(allowed(Call::Me(M::GetContinuousStates)), getters);
        assert_eq!(allowed(Call::Me(M::GetDerivatives)), [EventMode, ContinuousTimeMode, Terminated, Error]);
        assert_eq!(
            allowed(Call::Me(M::GetNominalsOfContinuousStates)),
            [Instantiated, EventMode, ContinuousTimeMode, Terminated, Error]
        );
        assert_eq!(allowed(Call::Cs(F::Terminate)), [EventMode, ContinuousTimeMode]);
        assert_eq!(allowed(Call::Cs(F::ExitInitializationMode)), [InitializationMode]);
        assert_eq!(allowed(Call::Cs(F::SetReal)), [Instantiated, InitializationMode, EventMode, ContinuousTimeMode]);
        assert_eq!(allowed(Call::Cs(F::SetBoolean)), [Instantiated, InitializationMode, EventMode]);
        assert_eq!(allowed(Call::Cs(F::GetInteger)), getters);
        assert_eq!(allowed(Call::Cs(F::Reset)).len(), 6);
        assert_eq!(allowed(Call::Cs(F::GetFmuState)).len(), 6);
        for f in [F::DoStep, F::CancelStep, F::GetStatus, F::GetBooleanStatus, F::SetRealInputDerivatives] {
            assert!(allowed(Call::Cs(f)).is_empty() && Call::Cs(f).is_cs_only(), "{f}");
        }
        assert_eq!(Call::all().len(), 40);
        assert_eq!(Call::all().iter().filter(|c| c.is_cs_only()).count(), 9);
        assert_eq!(Call::Cs(F::SetReal).footnote(ContinuousTimeMode), Some(5));
        assert_eq!(Call::Cs(F::SetInteger).footnote(EventMode), Some(4));
        for c in Call::all() {
            for s in MeState::ALL {
                if c.footnote(s).is_some() {
                    assert!(c.allowed_in(s), "{c} in {s} has a footnote but is not allowed");
                }
            }
        }
        assert_eq!(Call::Cs(F::ExitInitializationMode).next_state(InitializationMode), EventMode);
        assert_eq!(Call::Me(M::EnterContinuousTimeMode).next_state(EventMode), ContinuousTimeMode);
        assert_eq!(Call::Me(M::CompletedIntegratorStep).next_state(ContinuousTimeMode), ContinuousTimeMode);
    }

    #[test]
    fn model_exchange_probes_tell_the_states_apart_but_terminated_from_error() {
        use me::MeState::{self, *};
        for s in MeState::ALL {
            let found = me::state_from_probes(me::probe_signature(s)).unwrap();
            assert!(found == s || (s == Error && found == Terminated), "{s} read as {found}");
        }
        let mut classes: Vec<[bool; 4]> = MeState::ALL.iter().map(|&s| me::probe_signature(s)).collect();
        classes.dedup();
        assert_eq!(classes.len(), 5);
        assert!(me::indistinguishable(Terminated, Error) && !me::indistinguishable(EventMode, ContinuousTimeMode));
        assert_eq!(me::state_from_probes([false; 4]), None);
    }

    #[test]
    fn transitions_on_success() {
        assert_eq!(Function::EnterInitializationMode.next_state(Instantiated), InitializationMode);
        assert_eq!(Function::Reset.next_state(Error), Instantiated);
        assert_eq!(Function::GetReal.next_state(Terminated), Terminated);
        assert!(Function::GetStatus.is_status_query() && !Function::DoStep.is_status_query());
        assert_eq!(Function::ALL.len(), 30);
    }
}
