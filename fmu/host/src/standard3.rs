//! The FMI 3.0 state machine as the host expects it, written from the FMI 3.0.2 standard's
//! state descriptions ("Allowed Function Calls" of §2.3 common states, §3.2 Model Exchange
//! Continuous-Time Mode, §4.2 Co-Simulation Step Mode, §5.2 Scheduled Execution Clock
//! Activation and Clock Update Mode), not from any FMU's own table.
//!
//! The standard lists, for each state, the functions that may be called in it; a function
//! not listed must be refused with `fmi3Error` ("When detecting ... a function call not allowed
//! in the current state according to the respective state machine, the FMU must return
//! fmi3Error", §2.2.4). Where the text the host was written from does not settle a cell, the
//! cell is [`Allowed::Open`] with the reason, and either outcome (accepted, or refused with a
//! message) is accepted.

use std::fmt;

use crate::md3::Variability;
use crate::md3::{Causality, Kind, ModelDescription3, VarType};
use crate::standard::{named_enum, state_set};

named_enum! {
    /// The four ways to instantiate an FMI 3.0 FMU that have different state machines.
    pub enum Interface;
    fn name {
        /// `fmi3InstantiateCoSimulation(eventModeUsed = false)`.
        CsNoEvent => "Co-Simulation without event mode",
        /// `fmi3InstantiateCoSimulation(eventModeUsed = true)` (needs `hasEventMode`).
        CsEvent => "Co-Simulation with event mode",
        ModelExchange => "Model Exchange",
        ScheduledExecution => "Scheduled Execution",
    }
}

impl Interface {
    pub const fn kind(self) -> Kind {
        match self {
            Self::CsNoEvent | Self::CsEvent => Kind::CoSimulation,
            Self::ModelExchange => Kind::ModelExchange,
            Self::ScheduledExecution => Kind::ScheduledExecution,
        }
    }

    /// Whether the model description declares this interface (event mode: `hasEventMode`).
    pub fn declared(self, md: &ModelDescription3) -> bool {
        match self {
            Self::CsEvent => md.flag(Kind::CoSimulation, "hasEventMode"),
            other => md.has(other.kind()),
        }
    }

    /// The states of this interface's state machine.
    pub const fn states(self) -> &'static [State3] {
        use State3::*;
        match self {
            Self::CsNoEvent => &[
                Instantiated,
                ConfigurationMode,
                InitializationMode,
                StepMode,
                StepDiscarded,
                IntermediateUpdateMode,
                ReconfigurationMode,
                Terminated,
            ],
            Self::CsEvent => &[
                Instantiated,
                ConfigurationMode,
                InitializationMode,
                EventMode,
                StepMode,
                StepDiscarded,
                IntermediateUpdateMode,
                ReconfigurationMode,
                Terminated,
            ],
            Self::ModelExchange => &[
                Instantiated,
                ConfigurationMode,
                InitializationMode,
                EventMode,
                ContinuousTimeMode,
                ReconfigurationMode,
                Terminated,
            ],
            Self::ScheduledExecution => &[
                Instantiated,
                ConfigurationMode,
                InitializationMode,
                ClockActivationMode,
                ClockUpdateMode,
                ReconfigurationMode,
                Terminated,
            ],
        }
    }

    pub fn has_state(self, s: State3) -> bool {
        self.states().contains(&s)
    }

    /// The states a host can drive an instance of `md` into, with the reason for each state
    /// of the interface that it cannot reach.
    pub fn reachable(self, md: &ModelDescription3) -> Vec<State3> {
        self.states().iter().copied().filter(|s| s.unreachable_because(md).is_none()).collect()
    }

    /// The state `fmi3ExitInitializationMode` leads to.
    pub const fn after_initialization(self) -> State3 {
        match self {
            Self::CsNoEvent => State3::StepMode,
            Self::CsEvent | Self::ModelExchange => State3::EventMode,
            Self::ScheduledExecution => State3::ClockActivationMode,
        }
    }
}

named_enum! {
    /// The states of the FMI 3.0 state machines (the standard's names), and `Error`, which FMI
    /// 3.0 does not have (listed to say so).
    pub enum State3;
    fn name {
        Instantiated => "Instantiated",
        ConfigurationMode => "Configuration Mode",
        InitializationMode => "Initialization Mode",
        EventMode => "Event Mode",
        ContinuousTimeMode => "Continuous-Time Mode",
        StepMode => "Step Mode",
        StepDiscarded => "Step Discarded",
        ClockActivationMode => "Clock Activation Mode",
        ClockUpdateMode => "Clock Update Mode",
        IntermediateUpdateMode => "Intermediate Update Mode",
        ReconfigurationMode => "Reconfiguration Mode",
        Terminated => "Terminated",
        Error => "Error",
    }
}

use State3::*;

impl State3 {
    /// Why a host cannot drive an instance of `md` into this state; `None` if it can.
    pub fn unreachable_because(self, md: &ModelDescription3) -> Option<&'static str> {
        let structural = md.variables.iter().any(|v| v.causality == Causality::StructuralParameter);
        let tunable_structural = md
            .variables
            .iter()
            .any(|v| v.causality == Causality::StructuralParameter && v.variability == Variability::Tunable);
        match self {
            ConfigurationMode if !structural => {
                Some("no structural parameters, so fmi3EnterConfigurationMode must not be called (§2.3.3)")
            }
            ReconfigurationMode if !tunable_structural => Some(
                "no tunable structural parameters, so fmi3EnterConfigurationMode must not be called after initialization",
            ),
            ReconfigurationMode => Some("not driven by this host"),
            StepDiscarded => Some("only after fmi3DoStep returned fmi3Discard, which these FMUs never return"),
            IntermediateUpdateMode => {
                Some("only inside the FMU's call of the intermediateUpdate callback, which this host passes as NULL")
            }
            ClockUpdateMode => {
                Some("only inside the FMU's call of the clockUpdate callback, which this host passes as NULL")
            }
            Error => {
                Some("FMI 3.0 has no Error state: a function returning fmi3Error takes the FMU to Terminated (§2.3.1)")
            }
            _ => None,
        }
    }
}

/// The typed `fmi3Get`/`fmi3Set` functions: every variable type but Enumeration (accessed as
/// Int64) and Clock (`fmi3GetClock`/`fmi3SetClock`).
pub const TYPES: [VarType; 13] = [
    VarType::Float32,
    VarType::Float64,
    VarType::Int8,
    VarType::UInt8,
    VarType::Int16,
    VarType::UInt16,
    VarType::Int32,
    VarType::UInt32,
    VarType::Int64,
    VarType::UInt64,
    VarType::Boolean,
    VarType::String,
    VarType::Binary,
];

/// FMI 3.0's list of functions as data: the enum, `all()` in the list's order (a typed
/// function once for each type of the array after `for`) and each one's name after `fmi3`.
macro_rules! function_list {
    ($(#[$doc:meta])* pub enum $enum:ident { $($variant:ident $(($arg:ty) for $types:expr)? => $name:literal,)+ }) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
        pub enum $enum {
            $($variant $(($arg))?,)+
        }

        impl $enum {
            /// Every function, in the order of `fmi3FunctionTypes.h`.
            pub fn all() -> Vec<$enum> {
                let mut v = Vec::new();
                $(function_list!(@push v, $variant $(, $types)?);)+
                v
            }

            /// The name after `fmi3` (of a typed function, the part before its type's name).
            const fn base_name(self) -> &'static str {
                match self {
                    $(function_list!(@pattern $variant $(, $arg)?) => $name,)+
                }
            }
        }
    };
    (@push $v:ident, $variant:ident) => { $v.extend([Self::$variant]) };
    (@push $v:ident, $variant:ident, $types:expr) => { $v.extend($types.map(Self::$variant)) };
    (@pattern $variant:ident) => { Self::$variant };
    (@pattern $variant:ident, $arg:ty) => { Self::$variant(_) };
}

function_list! {
    /// Every FMI 3.0 function that takes an instance, `fmi3FreeInstance` aside (70).
    pub enum Function3 {
        SetDebugLogging => "SetDebugLogging",
        EnterInitializationMode => "EnterInitializationMode",
        ExitInitializationMode => "ExitInitializationMode",
        EnterEventMode => "EnterEventMode",
        Terminate => "Terminate",
        Reset => "Reset",
        Get(VarType) for TYPES => "Get",
        GetClock => "GetClock",
        Set(VarType) for TYPES => "Set",
        SetClock => "SetClock",
        GetNumberOfVariableDependencies => "GetNumberOfVariableDependencies",
        GetVariableDependencies => "GetVariableDependencies",
        GetFmuState => "GetFMUState",
        SetFmuState => "SetFMUState",
        FreeFmuState => "FreeFMUState",
        SerializedFmuStateSize => "SerializedFMUStateSize",
        SerializeFmuState => "SerializeFMUState",
        DeserializeFmuState => "DeserializeFMUState",
        GetDirectionalDerivative => "GetDirectionalDerivative",
        GetAdjointDerivative => "GetAdjointDerivative",
        EnterConfigurationMode => "EnterConfigurationMode",
        ExitConfigurationMode => "ExitConfigurationMode",
        GetIntervalDecimal => "GetIntervalDecimal",
        GetIntervalFraction => "GetIntervalFraction",
        GetShiftDecimal => "GetShiftDecimal",
        GetShiftFraction => "GetShiftFraction",
        SetIntervalDecimal => "SetIntervalDecimal",
        SetIntervalFraction => "SetIntervalFraction",
        SetShiftDecimal => "SetShiftDecimal",
        SetShiftFraction => "SetShiftFraction",
        EvaluateDiscreteStates => "EvaluateDiscreteStates",
        UpdateDiscreteStates => "UpdateDiscreteStates",
        EnterContinuousTimeMode => "EnterContinuousTimeMode",
        CompletedIntegratorStep => "CompletedIntegratorStep",
        SetTime => "SetTime",
        SetContinuousStates => "SetContinuousStates",
        GetContinuousStateDerivatives => "GetContinuousStateDerivatives",
        GetEventIndicators => "GetEventIndicators",
        GetContinuousStates => "GetContinuousStates",
        GetNominalsOfContinuousStates => "GetNominalsOfContinuousStates",
        GetNumberOfEventIndicators => "GetNumberOfEventIndicators",
        GetNumberOfContinuousStates => "GetNumberOfContinuousStates",
        EnterStepMode => "EnterStepMode",
        GetOutputDerivatives => "GetOutputDerivatives",
        DoStep => "DoStep",
        ActivateModelPartition => "ActivateModelPartition",
    }
}

/// Whether the standard allows a call in a state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Allowed {
    Yes,
    No,
    /// The text does not settle it: either outcome is accepted (the reason is shown).
    Open(&'static str),
}

/// What an optional function depends on in the model description.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Capability {
    /// A boolean attribute of the interface's element.
    Flag(&'static str),
    /// `maxOutputDerivativeOrder` > 0.
    OutputDerivatives,
    /// A variable with `causality = structuralParameter`.
    StructuralParameters,
    /// A variable of this type (for the typed functions only with `nValueReferences` > 0).
    VariablesOf(VarType),
}

impl Capability {
    pub fn holds(self, md: &ModelDescription3, kind: Kind) -> bool {
        match self {
            Self::Flag(name) => md.flag(kind, name),
            Self::OutputDerivatives => md.max_output_derivative_order() > 0,
            Self::StructuralParameters => md.variables.iter().any(|v| v.causality == Causality::StructuralParameter),
            Self::VariablesOf(t) => {
                if t == VarType::Clock {
                    md.of_type(VarType::Clock).next().is_some()
                } else {
                    md.accessed_by(t).next().is_some()
                }
            }
        }
    }

    pub fn describe(self) -> String {
        match self {
            Self::Flag(name) => format!("{name}=false"),
            Self::OutputDerivatives => "maxOutputDerivativeOrder=0".into(),
            Self::StructuralParameters => "no structural parameters".into(),
            Self::VariablesOf(t) => format!("no {} variables", t.name()),
        }
    }
}

state_set!(set, State3, u16);

/// Super state FMU State Settable (§2.3.1): every state of the instance's life.
const SETTABLE: u16 = set(&State3::ALL) & !set(&[Error]);
/// `fmi3Get{VariableType}`: §2.3 Initialization Mode, Event Mode, Intermediate Update Mode,
/// Terminated; §3.2 Continuous-Time Mode; §4.2 Step Mode (and Step Discarded); §5.2 Clock
/// Activation Mode.
const GETTERS: u16 = set(&[
    InitializationMode,
    EventMode,
    ContinuousTimeMode,
    StepMode,
    StepDiscarded,
    ClockActivationMode,
    IntermediateUpdateMode,
    Terminated,
]);
/// `fmi3Set{VariableType}`: §2.3 Instantiated, Configuration Mode, Initialization Mode,
/// Event Mode, Reconfiguration Mode, Intermediate Update Mode; §3.2, §4.2, §5.2 as above
/// (not Terminated, not Step Discarded).
const SETTERS: u16 = set(&[
    Instantiated,
    ConfigurationMode,
    InitializationMode,
    EventMode,
    ContinuousTimeMode,
    StepMode,
    ClockActivationMode,
    IntermediateUpdateMode,
    ReconfigurationMode,
]);
/// The partial derivatives: Initialization, Event, Continuous-Time, Step, Clock Activation
/// Mode and Terminated.
const DERIVATIVES: u16 =
    set(&[InitializationMode, EventMode, ContinuousTimeMode, StepMode, ClockActivationMode, Terminated]);
/// Super state Initialized but Terminated: where fmi3Terminate may be called.
const INITIALIZED: u16 = set(&[EventMode, ContinuousTimeMode, StepMode, StepDiscarded, ClockActivationMode]);
const ME_EVALUATION: u16 = set(&[InitializationMode, EventMode, ContinuousTimeMode, Terminated]);

impl Function3 {
    pub fn c_name(self) -> String {
        use Function3::*;
        match self {
            Get(t) => format!("fmi3Get{}", t.name()),
            Set(t) => format!("fmi3Set{}", t.name()),
            other => format!("fmi3{}", other.base_name()),
        }
    }

    /// The states (of any interface) the standard lists the function in, and those it leaves
    /// open, for interface `i`; only states of `i` count.
    fn masks(self, i: Interface) -> (u16, u16) {
        use Function3::*;
        use Interface::*;
        let me = i == ModelExchange;
        let cs = matches!(i, CsNoEvent | CsEvent);
        let events = matches!(i, CsEvent | ModelExchange);
        let se = i == ScheduledExecution;
        let only = |yes: bool, m: u16| if yes { m } else { 0 };
        let (yes, open) = match self {
            SetDebugLogging
            | Reset
            | GetFmuState
            | SetFmuState
            | FreeFmuState
            | SerializedFmuStateSize
            | SerializeFmuState
            | DeserializeFmuState => (SETTABLE, 0),
            EnterInitializationMode => (set(&[Instantiated]), 0),
            ExitInitializationMode => (set(&[InitializationMode]), 0),
            // §4.2: from Step Mode only if eventModeUsed; §3.2: from Continuous-Time Mode.
            EnterEventMode => (only(i == CsEvent, set(&[StepMode])) | only(me, set(&[ContinuousTimeMode])), 0),
            Terminate => (INITIALIZED, 0),
            Get(_) => (GETTERS, 0),
            // In Continuous-Time Mode only continuous-time inputs and states may be set (§3.2):
            // whether the setter of a type that has no continuous-time variables is then
            // allowed at all (with no variables) is open.
            Set(t) if me && !matches!(t, VarType::Float32 | VarType::Float64) => {
                (SETTERS & !set(&[ContinuousTimeMode]), set(&[ContinuousTimeMode]))
            }
            Set(_) => (SETTERS, 0),
            // §2.3 Event Mode; §5.2 Clock Update Mode (clocks need event mode in CS).
            GetClock => (only(events, set(&[EventMode])) | only(se, set(&[ClockUpdateMode])), 0),
            SetClock => (only(events, set(&[EventMode])), 0),
            // Listed in §3.2, §4.2, §5.2's states; the common states' lists the host was
            // written from do not name them.
            GetNumberOfVariableDependencies | GetVariableDependencies => (
                set(&[StepMode, ContinuousTimeMode, ClockActivationMode, ClockUpdateMode]),
                set(&[Instantiated, InitializationMode, EventMode, Terminated]),
            ),
            GetDirectionalDerivative | GetAdjointDerivative => (DERIVATIVES, 0),
            // §2.3 Instantiated (to Configuration Mode); Event, Step, Clock Activation Mode (to
            // Reconfiguration Mode).
            EnterConfigurationMode => (set(&[Instantiated, EventMode, StepMode, ClockActivationMode]), 0),
            ExitConfigurationMode => (set(&[ConfigurationMode, ReconfigurationMode]), 0),
            // §2.3 Initialization Mode and (input clocks) Event Mode; §5.2 Clock Activation and
            // Clock Update Mode. Without event mode a CS FMU cannot use clocks.
            GetIntervalDecimal | GetIntervalFraction => (
                only(events, set(&[InitializationMode, EventMode]))
                    | only(se, set(&[InitializationMode, ClockActivationMode, ClockUpdateMode])),
                only(i == CsNoEvent, set(&[InitializationMode])),
            ),
            GetShiftDecimal | GetShiftFraction => (
                only(events || se, set(&[InitializationMode])),
                only(events, set(&[EventMode])) | only(se, set(&[ClockActivationMode])),
            ),
            SetIntervalDecimal | SetIntervalFraction | SetShiftDecimal | SetShiftFraction => (
                0,
                only(events || se, set(&[Instantiated, InitializationMode]))
                    | only(events, set(&[EventMode]))
                    | only(se, set(&[ClockActivationMode])),
            ),
            EvaluateDiscreteStates => (0, only(events, set(&[EventMode]))),
            UpdateDiscreteStates => (only(events, set(&[EventMode])), 0),
            EnterContinuousTimeMode => (only(me, set(&[EventMode])), 0),
            CompletedIntegratorStep | SetContinuousStates => (only(me, set(&[ContinuousTimeMode])), 0),
            SetTime => (only(me, set(&[ContinuousTimeMode])), only(me, set(&[EventMode]))),
            GetContinuousStateDerivatives
            | GetEventIndicators
            | GetContinuousStates
            | GetNominalsOfContinuousStates => (only(me, ME_EVALUATION), 0),
            // §2.3 Instantiated and Event Mode, "can only be called in Model Exchange".
            GetNumberOfEventIndicators | GetNumberOfContinuousStates => (
                only(me, set(&[Instantiated, EventMode])),
                only(me, set(&[InitializationMode, ContinuousTimeMode, Terminated])),
            ),
            EnterStepMode => (only(i == CsEvent, set(&[EventMode])), 0),
            GetOutputDerivatives => (only(cs, set(&[StepMode, StepDiscarded, IntermediateUpdateMode, Terminated])), 0),
            DoStep => (only(cs, set(&[StepMode])), 0),
            ActivateModelPartition => (only(se, set(&[ClockActivationMode])), 0),
        };
        let of_i = i.states().iter().fold(0, |m, &s| m | (1 << s as u16));
        (yes & of_i, open & of_i & !yes)
    }

    /// [`Self::allowed`] for an instance of `md`: fmi3EnterConfigurationMode after
    /// initialization (to Reconfiguration Mode) only for a model with tunable structural
    /// parameters (§2.3.3: "must not be called" otherwise, so the FMU refuses it).
    pub fn allowed_for(self, md: &ModelDescription3, i: Interface, state: State3) -> Allowed {
        let structural = |tunable: bool| {
            md.variables.iter().any(|v| {
                v.causality == Causality::StructuralParameter && (!tunable || v.variability == Variability::Tunable)
            })
        };
        // (Without any structural parameter the function is unsupported: its capability says so.)
        if self == Self::EnterConfigurationMode && state != Instantiated && structural(false) && !structural(true) {
            return Allowed::No;
        }
        self.allowed(i, state)
    }

    /// Whether the standard allows the call in `state` of interface `i`.
    pub fn allowed(self, i: Interface, state: State3) -> Allowed {
        let (yes, open) = self.masks(i);
        let bit = 1 << state as u16;
        if yes & bit != 0 {
            Allowed::Yes
        } else if open & bit != 0 {
            Allowed::Open(self.open_reason())
        } else {
            Allowed::No
        }
    }

    /// Whether any state of interface `i` allows (or may allow) the function: if not, it is a
    /// function of another interface and may be refused with any message.
    pub fn belongs_to(self, i: Interface) -> bool {
        let (yes, open) = self.masks(i);
        yes | open != 0
    }

    const fn open_reason(self) -> &'static str {
        use Function3::*;
        match self {
            GetNumberOfVariableDependencies | GetVariableDependencies => {
                "the common states' lists do not name the dependency functions"
            }
            GetIntervalDecimal | GetIntervalFraction => "clocks without event mode",
            GetShiftDecimal | GetShiftFraction => "the shift is known after initialization",
            SetIntervalDecimal | SetIntervalFraction | SetShiftDecimal | SetShiftFraction => {
                "the states for setting intervals and shifts depend on the clock's kind"
            }
            EvaluateDiscreteStates => "only for FMUs with clocked partitions",
            SetTime => "fmi3SetTime in Event Mode",
            Set(_) => "a setter of a type without continuous-time variables in Continuous-Time Mode",
            GetNumberOfEventIndicators | GetNumberOfContinuousStates => "the counts after initialization",
            _ => "open",
        }
    }

    /// The capability an optional function needs. `None` for the functions every FMU
    /// implements.
    pub const fn capability(self) -> Option<Capability> {
        use Function3::*;
        Some(match self {
            GetFmuState | SetFmuState | FreeFmuState => Capability::Flag("canGetAndSetFMUState"),
            SerializedFmuStateSize | SerializeFmuState | DeserializeFmuState => {
                Capability::Flag("canSerializeFMUState")
            }
            GetDirectionalDerivative => Capability::Flag("providesDirectionalDerivatives"),
            GetAdjointDerivative => Capability::Flag("providesAdjointDerivatives"),
            GetNumberOfVariableDependencies | GetVariableDependencies => {
                Capability::Flag("providesPerElementDependencies")
            }
            EnterConfigurationMode | ExitConfigurationMode => Capability::StructuralParameters,
            GetOutputDerivatives => Capability::OutputDerivatives,
            GetClock | SetClock | GetIntervalDecimal | GetIntervalFraction | GetShiftDecimal | GetShiftFraction
            | SetIntervalDecimal | SetIntervalFraction | SetShiftDecimal | SetShiftFraction => {
                Capability::VariablesOf(VarType::Clock)
            }
            Get(t) | Set(t) => Capability::VariablesOf(t),
            _ => return None,
        })
    }

    /// Whether the call runs model code that may fail and take the instance to Terminated
    /// (§2.3.1) with a message.
    pub const fn may_fail_in_model(self) -> bool {
        matches!(
            self,
            Self::ExitInitializationMode
                | Self::DoStep
                | Self::UpdateDiscreteStates
                | Self::ActivateModelPartition
                | Self::CompletedIntegratorStep
        )
    }

    /// The state after a successful call in `state` of interface `i`, for every function but
    /// `fmi3SetFMUState` (whose result is the state that was saved).
    pub fn next_state(self, i: Interface, state: State3) -> State3 {
        use Function3::*;
        match self {
            EnterInitializationMode => InitializationMode,
            ExitInitializationMode => i.after_initialization(),
            EnterEventMode => EventMode,
            Terminate => Terminated,
            Reset => Instantiated,
            EnterConfigurationMode if state == Instantiated => ConfigurationMode,
            EnterConfigurationMode => ReconfigurationMode,
            ExitConfigurationMode if state == ConfigurationMode => Instantiated,
            ExitConfigurationMode => match i {
                Interface::ModelExchange => EventMode,
                Interface::ScheduledExecution => ClockActivationMode,
                _ => StepMode,
            },
            EnterContinuousTimeMode => ContinuousTimeMode,
            EnterStepMode => StepMode,
            _ => state,
        }
    }
}

impl fmt::Display for Function3 {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.c_name())
    }
}

/// The calls the host uses to tell the state of an instance. The first three change nothing:
/// `fmi3GetFloat64` and `fmi3SetFloat64` with `nValueReferences = 0`, and `fmi3SetFloat64` of
/// a fixed parameter to its start value (allowed for `initial = exact` variables in
/// Instantiated and Initialization Mode, refused for a fixed parameter afterwards, §2.3, §3.2,
/// §4.2, §5.2). They are allowed in different sets of states. Where they leave two states of
/// an interface (Event Mode and Step Mode in Co-Simulation, Event Mode and Continuous-Time
/// Mode in Model Exchange), a fourth call decides, which is only made last because it changes
/// the state: the call that leaves Event Mode (`fmi3EnterStepMode` in Co-Simulation,
/// `fmi3EnterContinuousTimeMode` in Model Exchange), allowed in Event Mode only.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Probe {
    GetNone,
    SetNone,
    SetFixedParameter,
    LeaveEventMode,
    LeaveConfigurationMode,
    LeaveInitializationMode,
}

pub const PROBES: [Probe; 3] = [Probe::GetNone, Probe::SetNone, Probe::SetFixedParameter];

impl Probe {
    /// Whether the standard accepts the probe in `state` of interface `i`.
    pub fn accepted(self, i: Interface, state: State3) -> bool {
        let f = match self {
            Self::GetNone => Function3::Get(VarType::Float64),
            Self::SetNone => Function3::Set(VarType::Float64),
            // Not in Configuration Mode: there only structural parameters are set (§2.3).
            Self::SetFixedParameter => {
                return matches!(state, Instantiated | InitializationMode);
            }
            Self::LeaveConfigurationMode => Function3::ExitConfigurationMode,
            Self::LeaveInitializationMode => Function3::ExitInitializationMode,
            Self::LeaveEventMode if i == Interface::ModelExchange => Function3::EnterContinuousTimeMode,
            Self::LeaveEventMode => Function3::EnterStepMode,
        };
        f.allowed(i, state) == Allowed::Yes
    }

    pub const fn describe(self) -> &'static str {
        match self {
            Self::GetNone => "fmi3GetFloat64(nValueReferences = 0)",
            Self::SetNone => "fmi3SetFloat64(nValueReferences = 0)",
            Self::SetFixedParameter => "fmi3SetFloat64(a fixed parameter, its start value)",
            Self::LeaveEventMode => "fmi3EnterStepMode or fmi3EnterContinuousTimeMode (last)",
            Self::LeaveConfigurationMode => "fmi3ExitConfigurationMode (last)",
            Self::LeaveInitializationMode => "fmi3ExitInitializationMode (last)",
        }
    }
}

/// Which of [`PROBES`] the standard accepts in `state`.
pub fn signature(i: Interface, state: State3) -> [bool; 3] {
    PROBES.map(|p| p.accepted(i, state))
}

/// The reachable states of `i` (in `candidates`) with this signature of the three
/// non-changing probes.
pub fn candidates(i: Interface, candidates: &[State3], sig: [bool; 3]) -> Vec<State3> {
    candidates.iter().copied().filter(|&s| signature(i, s) == sig).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn md() -> ModelDescription3 {
        crate::md3::parse(
            r#"<fmiModelDescription fmiVersion="3.0" modelName="M" instantiationToken="t">
            <ModelExchange modelIdentifier="M"/><CoSimulation modelIdentifier="M" hasEventMode="true"/>
            <ScheduledExecution modelIdentifier="M"/>
            <ModelVariables><Float64 name="p" valueReference="0" causality="parameter" variability="fixed" start="1"/>
            <Clock name="c" valueReference="1" causality="input" intervalVariability="fixed"/></ModelVariables>
            </fmiModelDescription>"#,
        )
        .unwrap()
    }

    #[test]
    fn seventy_functions_with_distinct_names() {
        let all = Function3::all();
        assert_eq!(all.len(), 70);
        let names: std::collections::BTreeSet<String> = all.iter().map(|f| f.c_name()).collect();
        assert_eq!(names.len(), 70);
        assert!(names.contains("fmi3GetFMUState") && names.contains("fmi3SetBinary") && names.contains("fmi3DoStep"));
    }

    #[test]
    fn only_states_of_the_interface_allow_anything_and_error_is_no_state() {
        for i in Interface::ALL {
            for f in Function3::all() {
                for s in State3::ALL {
                    if !i.has_state(s) {
                        assert_eq!(f.allowed(i, s), Allowed::No, "{f} in {s} of {i}");
                    }
                }
            }
            assert!(!i.has_state(Error));
            assert!(i.has_state(Instantiated) && i.has_state(InitializationMode) && i.has_state(Terminated));
        }
    }

    #[test]
    fn every_transition_is_allowed_and_leads_to_a_state_of_the_interface() {
        for i in Interface::ALL {
            for f in Function3::all() {
                for &s in i.states() {
                    if f.allowed(i, s) == Allowed::Yes {
                        let next = f.next_state(i, s);
                        assert!(i.has_state(next), "{f} in {s} of {i} leads to {next}");
                    }
                }
            }
            // The standard's main path.
            assert_eq!(Function3::EnterInitializationMode.allowed(i, Instantiated), Allowed::Yes);
            assert_eq!(Function3::ExitInitializationMode.next_state(i, InitializationMode), i.after_initialization());
            assert_eq!(Function3::Terminate.allowed(i, i.after_initialization()), Allowed::Yes);
            assert_eq!(Function3::Reset.allowed(i, Terminated), Allowed::Yes);
            assert_eq!(Function3::Reset.next_state(i, Terminated), Instantiated);
            for &s in i.states() {
                assert_eq!(Function3::GetFmuState.allowed(i, s), Allowed::Yes, "FMU State Settable: {s}");
                assert_eq!(Function3::Set(VarType::Float64).allowed(i, Terminated), Allowed::No);
            }
        }
        let (cs, me, se) = (Interface::CsEvent, Interface::ModelExchange, Interface::ScheduledExecution);
        assert_eq!(Function3::DoStep.allowed(cs, StepMode), Allowed::Yes);
        assert_eq!(Function3::DoStep.allowed(cs, EventMode), Allowed::No);
        assert_eq!(Function3::EnterStepMode.next_state(cs, EventMode), StepMode);
        assert_eq!(Function3::EnterEventMode.allowed(Interface::CsNoEvent, StepMode), Allowed::No);
        assert!(!Function3::EnterEventMode.belongs_to(Interface::CsNoEvent));
        assert_eq!(Function3::EnterContinuousTimeMode.next_state(me, EventMode), ContinuousTimeMode);
        assert_eq!(Function3::SetContinuousStates.allowed(me, EventMode), Allowed::No);
        assert_eq!(Function3::ActivateModelPartition.allowed(se, ClockActivationMode), Allowed::Yes);
        assert!(!Function3::DoStep.belongs_to(me) && !Function3::SetTime.belongs_to(cs));
        assert!(!Function3::UpdateDiscreteStates.belongs_to(se));
    }

    #[test]
    fn probes_tell_every_reachable_state_apart() {
        let md = md();
        for i in Interface::ALL {
            let reachable = i.reachable(&md);
            for &s in &reachable {
                let same = candidates(i, &reachable, signature(i, s));
                assert!(same.contains(&s));
                match same.len() {
                    1 => {}
                    2 => {
                        // The fourth probe separates the pair.
                        let [a, b] = [same[0], same[1]];
                        assert_ne!(
                            Probe::LeaveEventMode.accepted(i, a),
                            Probe::LeaveEventMode.accepted(i, b),
                            "{a} / {b} of {i}"
                        );
                    }
                    _ => panic!("{s} of {i} shares its signature with {same:?}"),
                }
            }
        }
        assert_eq!(
            Interface::CsEvent.reachable(&md),
            [Instantiated, InitializationMode, EventMode, StepMode, Terminated]
        );
        assert_eq!(
            Interface::ScheduledExecution.reachable(&md),
            [Instantiated, InitializationMode, ClockActivationMode, Terminated]
        );
    }

    #[test]
    fn capabilities_follow_the_model_description() {
        let md = md();
        assert!(Function3::GetClock.capability().unwrap().holds(&md, Kind::CoSimulation));
        assert!(!Function3::Get(VarType::Int32).capability().unwrap().holds(&md, Kind::CoSimulation));
        assert!(Function3::Get(VarType::Float64).capability().unwrap().holds(&md, Kind::CoSimulation));
        assert!(!Function3::GetFmuState.capability().unwrap().holds(&md, Kind::CoSimulation));
        assert!(!Function3::EnterConfigurationMode.capability().unwrap().holds(&md, Kind::CoSimulation));
        assert_eq!(Function3::DoStep.capability(), None);
    }
}
