//! The FMI 3.0 `modelDescription.xml`, from the same variable table as the FMI 2.0 one
//! ([`crate::describe`], whose checks, units, log categories and default experiment it shares):
//! byte-stable, attributes in a fixed order.
//!
//! What differs from FMI 2.0: the root carries `instantiationToken` instead of `guid`; a
//! variable is one element named by its type (`Float64`, `Int32`, `Boolean`) with the type's
//! attributes on it; `time` is declared as the independent variable, after the model's
//! variables; `<ModelStructure>` names unknowns and dependencies by value reference. A value
//! reference is the variable's 1-based position in `<ModelVariables>`
//! ([`Standard::value_reference`]): the FMI 2.0 value reference plus one, then `time`, then the
//! clock. Offered: Co-Simulation (with event mode if the importer asks), Model Exchange where
//! the model offers it, with FMU state and, where the model has them, directional and adjoint
//! derivatives; Scheduled Execution, where the model has a clock, only in the
//! [`Fmi3Variant::Scheduled`] description, because importers without clocks (OMSimulator 3.0)
//! refuse a description that declares a `<Clock>`.

use std::io;

use quick_xml::events::{BytesDecl, Event};

use crate::calls::Standard;
use crate::describe::{
    Attrs, Xml, dependency_attributes, element, empty, is_initial_unknown, render, state_of,
    write_log_categories_and_experiment, write_type_definitions, write_units,
};
use crate::model::{Model, instantiation_token, scheduled_instantiation_token};
use crate::var::{Causality, Dimension, Initial, Var, VarType, declares_time};

/// Which of a model's FMI 3.0 descriptions: both are served by the same binary, with the same
/// variables, value references and instantiation token.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fmi3Variant {
    /// Co-Simulation and Model Exchange, no `<Clock>`: what every FMI 3.0 importer reads. A
    /// sampled model's samples are time events here.
    Plain,
    /// As [`Self::Plain`], plus Scheduled Execution and the model's `<Clock>` (for a model
    /// with [`Model::SAMPLE_CLOCK`]; for one without, the same text as [`Self::Plain`]).
    Scheduled,
}

/// The FMI 3.0 modelDescription.xml text of slave `S` (its [`Fmi3Variant::Plain`] form);
/// panics on an invalid variable table, as [`crate::model_description`] does.
pub fn model_description_fmi3<S: Model>(generation_tool: &str) -> String {
    model_description_fmi3_variant::<S>(generation_tool, Fmi3Variant::Plain)
}

/// The FMI 3.0 modelDescription.xml text of slave `S` in the form `variant`.
pub fn model_description_fmi3_variant<S: Model>(generation_tool: &str, variant: Fmi3Variant) -> String {
    render::<S>(|w| write_document::<S>(w, generation_tool, variant == Fmi3Variant::Scheduled))
}

/// The FMI 3.0 value reference of the variable at `index` of the model's table `vars`.
fn vr<S>(vars: &[Var<S>], index: usize) -> String {
    Standard::Fmi3.value_reference(index as u32, declares_time(vars)).to_string()
}

/// The value reference of `time`, the independent variable: the model's own if its table
/// declares it, else the one after the model's.
pub fn time_value_reference<S: Model>() -> u32 {
    let vars = S::VARIABLES;
    let index = vars.iter().position(|v| v.causality() == Causality::Independent).unwrap_or(vars.len());
    Standard::Fmi3.value_reference(index as u32, declares_time(vars))
}

fn write_document<S: Model>(w: &mut Xml, generation_tool: &str, scheduled: bool) -> io::Result<()> {
    let clock = S::SAMPLE_CLOCK.filter(|_| scheduled);
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    let root: Attrs = vec![
        ("fmiVersion", "3.0".into()),
        ("modelName", S::MODEL_NAME.into()),
        (
            "instantiationToken",
            if clock.is_some() { scheduled_instantiation_token::<S>() } else { instantiation_token::<S>() },
        ),
        ("description", S::DESCRIPTION.into()),
        ("generationTool", generation_tool.into()),
        ("variableNamingConvention", "flat".into()),
    ];
    element(w, "fmiModelDescription", root, |w| {
        let flag = |b: bool| b.to_string();
        // What every interface element declares alike, then the derivatives' flags (not for
        // Scheduled Execution, which offers none), then the element's own.
        let common = || -> Attrs {
            vec![
                ("modelIdentifier", S::MODEL_NAME.into()),
                ("canBeInstantiatedOnlyOncePerProcess", flag(false)),
                ("canGetAndSetFMUState", flag(true)),
                ("canSerializeFMUState", flag(true)),
            ]
        };
        let with_derivatives = |own: Vec<(&'static str, String)>| -> Attrs {
            let mut attrs = common();
            attrs.push(("providesDirectionalDerivatives", flag(S::PROVIDES_DIRECTIONAL_DERIVATIVE)));
            attrs.push(("providesAdjointDerivatives", flag(S::PROVIDES_DIRECTIONAL_DERIVATIVE)));
            attrs.extend(own);
            attrs
        };
        if S::MODEL_EXCHANGE {
            // No iteration inside the FMU: every equation is explicit.
            empty(w, "ModelExchange", with_derivatives(vec![("needsCompletedIntegratorStep", flag(false))]))?;
        }
        let co_simulation = vec![
            ("canHandleVariableCommunicationStepSize", flag(S::CAN_HANDLE_VARIABLE_COMMUNICATION_STEP_SIZE)),
            // The model's time events (a controller's samples, the bump's edges) are handed to
            // the importer's Event Mode when it asks for it (eventModeUsed).
            ("hasEventMode", flag(true)),
        ];
        empty(w, "CoSimulation", with_derivatives(co_simulation))?;
        if clock.is_some() {
            empty(w, "ScheduledExecution", common())?;
        }
        write_units(w, S::VARIABLES)?;
        write_type_definitions(w, S::VARIABLES, Standard::Fmi3)?;
        write_log_categories_and_experiment::<S>(w, "fmi3")?;
        write_variables::<S>(w, clock)?;
        let (states, indicators) =
            if S::MODEL_EXCHANGE { (S::CONTINUOUS_STATES, S::EVENT_INDICATORS) } else { (&[][..], &[][..]) };
        write_structure(w, S::VARIABLES, states, indicators)
    })
}

/// The model's variables in table order, `time`, then the clock if `clock`: each at the
/// position its value reference says.
fn write_variables<S: Model>(w: &mut Xml, clock: Option<crate::SampleClock>) -> io::Result<()> {
    let fresh = S::new();
    element(w, "ModelVariables", vec![], |w| {
        for (index, v) in S::VARIABLES.iter().enumerate() {
            let mut attrs: Attrs = vec![("name", v.name().into()), ("valueReference", vr(S::VARIABLES, index))];
            attrs.extend(v.enumeration_type().map(|of| ("declaredType", of.name.into())));
            attrs.extend(v.description().map(|d| ("description", d.into())));
            attrs.push(("causality", v.causality().as_str().into()));
            attrs.push(("variability", v.get_variability().as_str().into()));
            if v.initial_is_explicit() {
                attrs.extend(v.get_initial().map(|i| ("initial", i.as_str().into())));
            }
            attrs.extend(v.get_unit().map(|u| ("unit", u.into())));
            attrs.extend(v.get_min().map(|m| ("min", crate::var::format_real(m))));
            attrs.extend(v.get_max().map(|m| ("max", crate::var::format_real(m))));
            // A String's start value is a child element, `<Start value="..."/>` (FMI 3.0 §2.4.7.5).
            let child_start = matches!(v.var_type(), VarType::String | VarType::Binary);
            let string_start = (v.has_start() && child_start).then(|| v.start_text(&fresh));
            if v.has_start() && string_start.is_none() {
                attrs.push(("start", v.start_text(&fresh)));
            }
            if v.is_reinit() {
                attrs.push(("reinit", "true".into()));
            }
            // A state derivative names its state by value reference.
            if let Some(state) = state_of(v, S::VARIABLES, S::CONTINUOUS_STATES) {
                attrs.push(("derivative", vr(S::VARIABLES, state)));
            }
            match string_start {
                Some(start) => {
                    element(w, v.var_type().fmi3_name(), attrs, |w| empty(w, "Start", vec![("value", start)]))?
                }
                None if v.is_array() => element(w, v.var_type().fmi3_name(), attrs, |w| {
                    for dimension in v.dimensions() {
                        empty(w, "Dimension", vec![dimension_attribute(S::VARIABLES, *dimension)])?;
                    }
                    Ok(())
                })?,
                None => empty(w, v.var_type().fmi3_name(), attrs)?,
            }
        }
        if !declares_time(S::VARIABLES) {
            empty(
                w,
                "Float64",
                vec![
                    ("name", "time".into()),
                    ("valueReference", time_value_reference::<S>().to_string()),
                    ("description", "Simulation time".into()),
                    ("causality", "independent".into()),
                    ("variability", "continuous".into()),
                ],
            )?;
        }
        if let Some(clock) = clock {
            let interval =
                S::VARIABLES.iter().position(|v| v.name() == clock.interval && v.var_type() == VarType::Real);
            assert!(interval.is_some(), "the clock's interval {} is not a Float64 variable", clock.interval);
            empty(
                w,
                "Clock",
                vec![
                    ("name", clock.name.into()),
                    ("valueReference", clock_value_reference::<S>().to_string()),
                    ("description", clock.description.into()),
                    ("causality", "input".into()),
                    // The interval is the parameter's value: set before initialization, then fixed.
                    ("intervalVariability", "fixed".into()),
                ],
            )?;
        }
        Ok(())
    })
}

/// A `<Dimension>`'s attribute: its fixed size, or its structural parameter's value reference.
fn dimension_attribute<S>(vars: &[Var<S>], dimension: Dimension) -> (&'static str, String) {
    match dimension {
        Dimension::Fixed(n) => ("start", n.to_string()),
        Dimension::Of(name) => {
            let index = vars.iter().position(|v| v.name() == name);
            let index = index.unwrap_or_else(|| panic!("dimension {name} is not a variable of the table"));
            ("valueReference", vr(vars, index))
        }
    }
}

/// The value reference of the model's clock ([`Model::SAMPLE_CLOCK`]): the one after `time`'s
/// (declared in the [`Fmi3Variant::Scheduled`] description only).
pub fn clock_value_reference<S: Model>() -> u32 {
    Standard::Fmi3.value_reference(S::VARIABLES.len() as u32 + 1, declares_time(S::VARIABLES))
}

/// `<Output>` for every output, `<ContinuousStateDerivative>` for every state derivative (Model
/// Exchange), `<InitialUnknown>` for the outputs with initial approx or calculated, the state
/// derivatives and the calculated parameters, then `<EventIndicator>` for each event indicator
/// (Model Exchange; it depends on every known). The knowns are the inputs and, in Model Exchange,
/// the continuous states (a Co-Simulation importer has no states to know, as in FMI 2.0's shared
/// structure); in Initialization Mode the inputs and exact parameters, and a state, its
/// derivative and an output that depends on a state depend on all of them (no `dependencies`
/// attribute), as in FMI 2.0.
fn write_structure<S>(w: &mut Xml, vars: &[Var<S>], states: &[(&str, &str)], indicators: &[&str]) -> io::Result<()> {
    let is_state = |k: &Var<S>| states.iter().any(|&(x, _)| x == k.name());
    let is_derivative = |v: &Var<S>| states.iter().any(|&(_, dx)| dx == v.name());
    let known_while_running = |k: &Var<S>| k.causality() == Causality::Input || is_state(k);
    let known_at_init = |k: &Var<S>| k.causality() == Causality::Input || k.get_initial() == Some(Initial::Exact);
    element(w, "ModelStructure", vec![], |w| {
        for (index, v) in vars.iter().enumerate().filter(|(_, v)| v.causality() == Causality::Output) {
            write_unknown(w, "Output", vars, index, v, known_while_running)?;
        }
        for &(_, dx) in states {
            if let Some((index, v)) = vars.iter().enumerate().find(|(_, v)| v.name() == dx) {
                write_unknown(w, "ContinuousStateDerivative", vars, index, v, known_while_running)?;
            }
        }
        for (index, v) in vars.iter().enumerate().filter(|(_, v)| is_initial_unknown(v, states)) {
            // A state, and what depends on one, depend at initialization on what the states
            // start from: on every known (no `dependencies` attribute).
            let on_states = v.dependencies().iter().any(|d| states.iter().any(|&(x, _)| x == *d));
            if is_derivative(v) || is_state(v) || on_states {
                empty(w, "InitialUnknown", vec![("valueReference", vr(vars, index))])?;
            } else {
                write_unknown(w, "InitialUnknown", vars, index, v, known_at_init)?;
            }
        }
        for &name in indicators {
            if let Some(index) = vars.iter().position(|v| v.name() == name) {
                empty(w, "EventIndicator", vec![("valueReference", vr(vars, index))])?;
            }
        }
        Ok(())
    })
}

fn write_unknown<S>(
    w: &mut Xml,
    element_name: &str,
    vars: &[Var<S>],
    index: usize,
    v: &Var<S>,
    known: impl Fn(&Var<S>) -> bool,
) -> io::Result<()> {
    let mut attrs: Attrs = vec![("valueReference", vr(vars, index))];
    let declared = declares_time(vars);
    attrs
        .extend(dependency_attributes(vars, v, known, |j| Standard::Fmi3.value_reference(j as u32, declared) as usize));
    empty(w, element_name, attrs)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ffi::testing::Toy;

    #[test]
    fn toy_description_has_the_fmi3_shape() {
        let xml = crate::model_description_fmi3::<Toy>("test");
        let token = format!("instantiationToken=\"{}\"", crate::model::instantiation_token::<Toy>());
        crate::describe::tests::assert_toy_header(&xml, "3.0", &token);
        assert!(!xml.contains("guid="));
        let time = time_value_reference::<Toy>();
        assert!(xml.contains(&format!(
            "<Float64 name=\"time\" valueReference=\"{time}\" description=\"Simulation time\" causality=\"independent\""
        )));
        assert!(xml.contains(
            "<Float64 name=\"u\" valueReference=\"1\" causality=\"input\" variability=\"continuous\" unit=\"m\" start=\"0\"/>"
        ));
        assert!(xml.contains("<Boolean "));
        assert!(xml.contains("hasEventMode=\"true\""));
        assert!(!xml.contains("<ScheduledExecution"), "Toy has no clock");
        assert!(xml.contains("<Output valueReference=\"2\" dependencies=\"\" dependenciesKind=\"\"/>"), "{xml}");
        assert!(!xml.contains("<ScalarVariable"));
        assert_eq!(xml, model_description_fmi3::<Toy>("test"), "byte-stable");
        assert_eq!(xml, model_description_fmi3_variant::<Toy>("test", Fmi3Variant::Scheduled), "no clock to add");
    }

    /// Each variable's value reference is its 1-based position, `time` last: what OMSimulator
    /// reads `dependencies` as.
    #[test]
    fn value_references_are_positions() {
        let xml = model_description_fmi3::<Toy>("test");
        let variables = &xml[xml.find("<ModelVariables>").unwrap()..xml.find("</ModelVariables>").unwrap()];
        let references: Vec<u32> = variables
            .lines()
            .filter_map(|line| line.split("valueReference=\"").nth(1))
            .map(|rest| rest[..rest.find('"').unwrap()].parse().unwrap())
            .collect();
        let positions: Vec<u32> = (1..=references.len() as u32).collect();
        assert_eq!(references, positions);
        assert_eq!(references.len(), Toy::VARIABLES.len() + 1);
        assert_eq!(time_value_reference::<Toy>(), Toy::VARIABLES.len() as u32 + 1);
    }

    /// Dahlquist's layout: time declared first, so both standards number by index from 0.
    struct Timed {
        time: f64,
        x: f64,
    }

    static TIMED: [Var<Timed>; 3] = [
        Var::real("time", Causality::Independent, |s| s.time),
        Var::real("x", Causality::Output, |s: &Timed| s.x).initial(Initial::Exact).set_real(|s, v| s.x = v),
        Var::real("der(x)", Causality::Local, |s: &Timed| -s.x).depends_on(&["x"]),
    ];

    impl Model for Timed {
        const MODEL_NAME: &'static str = "Timed";
        const DESCRIPTION: &'static str = "x' = -x";
        const DEFAULT_EXPERIMENT: crate::DefaultExperiment =
            crate::DefaultExperiment { start_time: 0.0, stop_time: 1.0, step_size: Some(0.1), tolerance: None };
        const VARIABLES: &'static [Var<Self>] = &TIMED;
        const MODEL_EXCHANGE: bool = true;
        const CONTINUOUS_STATES: &'static [(&'static str, &'static str)] = &[("x", "der(x)")];
        fn new() -> Self {
            Self { time: 0.0, x: 1.0 }
        }
        fn exit_initialization(&mut self, _: f64) -> Result<(), crate::ModelError> {
            Ok(())
        }
        fn do_step(&mut self, t: f64, h: f64) -> Result<(), crate::ModelError> {
            self.time = t + h;
            Ok(())
        }
        fn state_fields(&mut self, _: &mut crate::StateFields<'_>) {}
    }

    #[test]
    fn a_declared_time_keeps_the_tables_numbering_in_both_standards() {
        let xml = model_description_fmi3::<Timed>("test");
        assert!(
            xml.contains(
                "<Float64 name=\"time\" valueReference=\"0\" causality=\"independent\" variability=\"continuous\"/>"
            ),
            "{xml}"
        );
        assert_eq!(xml.matches("causality=\"independent\"").count(), 1, "no second time");
        assert!(xml.contains("<Float64 name=\"x\" valueReference=\"1\" causality=\"output\""), "{xml}");
        assert!(xml.contains("name=\"der(x)\" valueReference=\"2\""), "{xml}");
        assert!(xml.contains("derivative=\"1\""), "{xml}");
        assert!(xml.contains("<ContinuousStateDerivative valueReference=\"2\" dependencies=\"1\""), "{xml}");
        assert_eq!(time_value_reference::<Timed>(), 0);
        let fmi2 = crate::model_description::<Timed>("test");
        assert!(fmi2.contains(
            "<ScalarVariable name=\"time\" valueReference=\"0\" causality=\"independent\" variability=\"continuous\">"
        ), "{fmi2}");
        assert!(fmi2.contains("<ScalarVariable name=\"x\" valueReference=\"1\""), "{fmi2}");
        // FMI 2.0 `derivative` and `dependencies` are 1-based indices: x is the second variable.
        assert!(fmi2.contains("<Real derivative=\"2\"/>"), "{fmi2}");
    }

    #[test]
    fn the_independent_variable_is_checked() {
        let settable = Var::real("time", Causality::Independent, |s: &Timed| s.time).set_real(|s, v| s.time = v);
        assert!(settable.check().is_err());
        let discrete: Var<Timed> =
            Var::real("time", Causality::Independent, |s: &Timed| s.time).variability(crate::Variability::Discrete);
        assert!(discrete.check().is_err());
        let two = [
            Var::<Timed>::real("t1", Causality::Independent, |s| s.time),
            Var::real("t2", Causality::Independent, |s| s.time),
        ];
        assert!(crate::describe::check_table(&two, &[], &[]).is_err());
        // A start value the importer may set needs a setter.
        let unsettable = [Var::real("x", Causality::Output, |s: &Timed| s.x).initial(Initial::Exact)];
        assert!(crate::describe::check_table(&unsettable, &[], &[]).is_err());
    }
}
