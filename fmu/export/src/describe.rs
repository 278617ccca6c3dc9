//! `modelDescription.xml` generated from the variable table: byte-stable (no timestamps),
//! attributes in a fixed order, so the checked-in XML changes only when the interface does.

use std::io;

use quick_xml::Writer;
use quick_xml::events::{BytesDecl, Event};

use crate::calls::Standard;
use crate::logging::Category;
use crate::model::{Model, guid};
use crate::var::{Causality, Initial, Var, format_real};

pub(crate) type Attrs<'a> = Vec<(&'a str, String)>;
pub(crate) type Xml = Writer<Vec<u8>>;

/// The modelDescription.xml text of slave `S`.
///
/// Panics with a descriptive message if the variable table breaks an FMI 2.0 rule
/// (duplicate names, illegal causality/variability/initial, unknown `depends_on` input),
/// so an FMU crate's test fails before an importer would.
pub fn model_description<S: Model>(generation_tool: &str) -> String {
    render::<S>(|w| write_document::<S>(w, generation_tool))
}

/// The checked table of `S` written by `write` as an indented XML document; both standards'
/// model descriptions are made this way.
pub(crate) fn render<S: Model>(write: impl FnOnce(&mut Xml) -> io::Result<()>) -> String {
    if let Err(message) = check_table(S::VARIABLES, S::CONTINUOUS_STATES, S::EVENT_INDICATORS) {
        panic!("{}: invalid variable table: {message}", S::MODEL_NAME);
    }
    // FMI 2.0 has no arrays: a model whose interface or states are arrays cannot be described.
    let array_interface = S::VARIABLES.iter().any(|v| v.is_array() && v.causality() == Causality::Input)
        || crate::var::states_have_arrays(S::VARIABLES, S::CONTINUOUS_STATES);
    if S::FMI2 && array_interface {
        panic!(
            "{}: its inputs or continuous states are arrays, which FMI 2.0 has not: set Model::FMI2 = false",
            S::MODEL_NAME
        );
    }
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    write(&mut w).expect("writing to a Vec cannot fail");
    let mut text = String::from_utf8(w.into_inner()).expect("the writer emits UTF-8");
    text.push('\n');
    text
}

/// The position in the table of the state whose derivative `v` is, if it is one.
pub(crate) fn state_of<S>(v: &Var<S>, vars: &[Var<S>], states: &[(&str, &str)]) -> Option<usize> {
    let &(x, _) = states.iter().find(|&&(_, dx)| dx == v.name())?;
    vars.iter().position(|s| s.name() == x)
}

/// Whether `v` is an unknown of Initialization Mode: a state derivative, an output with initial
/// approx or calculated, or a calculated parameter (FMI 2.0.4 §2.2.8, FMI 3.0 §2.4.8).
pub(crate) fn is_initial_unknown<S>(v: &Var<S>, states: &[(&str, &str)]) -> bool {
    match v.causality() {
        _ if states.iter().any(|&(_, dx)| dx == v.name()) => true,
        // A state the model computes at initialization (FMI 2.0.4 §2.2.8, FMI 3.0 §2.4.8).
        _ if states.iter().any(|&(x, _)| x == v.name()) => {
            matches!(v.get_initial(), Some(Initial::Approx | Initial::Calculated))
        }
        Causality::Output => matches!(v.get_initial(), Some(Initial::Approx | Initial::Calculated)),
        Causality::CalculatedParameter => true,
        _ => false,
    }
}

/// The `dependencies` and `dependenciesKind` attributes of unknown `v`: the knowns it depends on
/// that `known` admits, in table order, each as `number(position)` (FMI 2.0: the 1-based index,
/// FMI 3.0: the value reference), all of kind "dependent".
pub(crate) fn dependency_attributes<S>(
    vars: &[Var<S>],
    v: &Var<S>,
    known: impl Fn(&Var<S>) -> bool,
    number: impl Fn(usize) -> usize,
) -> [(&'static str, String); 2] {
    let deps: Vec<String> = vars
        .iter()
        .enumerate()
        .filter(|(_, k)| v.dependencies().contains(&k.name()) && known(k))
        .map(|(j, _)| number(j).to_string())
        .collect();
    let kinds = vec!["dependent"; deps.len()];
    [("dependencies", deps.join(" ")), ("dependenciesKind", kinds.join(" "))]
}

/// The arrays' rules: each dimension a size or an earlier structural parameter (a scalar UInt64,
/// so that an FMU state restores it before the arrays it sizes), a state and its derivative of
/// the same dimensions, and a declared independent variable (FMI 3.0's `time` after the table
/// would be read in the same call as arrays, whose counts only the core knows).
fn check_arrays<S>(vars: &[Var<S>], states: &[(&str, &str)]) -> Result<(), String> {
    if !vars.iter().any(Var::is_array) {
        return Ok(());
    }
    if !crate::var::declares_time(vars) {
        return Err("a table with arrays declares its independent variable (Causality::Independent)".into());
    }
    for (index, v) in vars.iter().enumerate() {
        for dimension in v.dimensions() {
            let crate::Dimension::Of(name) = *dimension else { continue };
            let sizes = vars[..index].iter().find(|p| p.name() == name);
            let valid = sizes.is_some_and(|p| {
                p.var_type() == crate::VarType::UInt64
                    && !p.is_array()
                    && (p.causality() == Causality::StructuralParameter
                        || p.get_variability() == crate::Variability::Constant)
            });
            if !valid {
                return Err(format!(
                    "array {}: dimension {name} is not a UInt64 structural parameter (or constant) declared before it",
                    v.name()
                ));
            }
        }
    }
    for &(x, dx) in states {
        let find = |name: &str| vars.iter().find(|v| v.name() == name);
        if let (Some(x), Some(dx)) = (find(x), find(dx)) {
            if x.dimensions() != dx.dimensions() {
                return Err(format!("state {} and its derivative {} have different dimensions", x.name(), dx.name()));
            }
        }
    }
    Ok(())
}

pub(crate) fn check_table<S>(vars: &[Var<S>], states: &[(&str, &str)], indicators: &[&str]) -> Result<(), String> {
    let is_state = |name: &str| states.iter().any(|&(x, _)| x == name);
    for &name in indicators {
        let v =
            vars.iter().find(|v| v.name() == name).ok_or_else(|| format!("event indicator {name} is not declared"))?;
        let readable = matches!(v.causality(), Causality::Local | Causality::Output);
        if v.var_type() != crate::VarType::Real || v.get_variability() != crate::Variability::Continuous || !readable {
            return Err(format!("event indicator {name} must be a continuous Real local or output"));
        }
    }
    check_arrays(vars, states)?;
    // A start value the importer may set needs a setter (FMI 2.0.4 §3.2.3).
    if let Some(v) = vars.iter().find(|v| v.has_initial_value() && !v.is_settable()) {
        return Err(format!("{} has initial exact or approx, so the importer may set it: it needs a setter", v.name()));
    }
    if let Some(v) = vars.iter().find(|v| v.is_reinit() && !is_state(v.name())) {
        return Err(format!("{} is marked reinit but is not a continuous state", v.name()));
    }
    for &(x, dx) in states {
        for name in [x, dx] {
            let v = vars
                .iter()
                .find(|v| v.name() == name)
                .ok_or_else(|| format!("state variable {name} is not declared"))?;
            if v.var_type() != crate::VarType::Real || v.get_variability() != crate::Variability::Continuous {
                return Err(format!("state variable {name} must be a continuous Real"));
            }
        }
    }
    for (i, a) in vars.iter().filter_map(Var::enumeration_type).enumerate() {
        if vars.iter().filter_map(Var::enumeration_type).take(i).any(|b| b.name == a.name && b != a) {
            return Err(format!("two different enumeration types are named {}", a.name));
        }
    }
    if vars.iter().filter(|v| v.causality() == Causality::Independent).count() > 1 {
        return Err("more than one independent variable".into());
    }
    for (vr, v) in vars.iter().enumerate() {
        v.check().map_err(|e| format!("variable {} (vr {vr}): {e}", v.name()))?;
        if vars[..vr].iter().any(|other| other.name() == v.name()) {
            return Err(format!("variable name {} is declared twice", v.name()));
        }
        let is_derivative = states.iter().any(|&(_, dx)| dx == v.name());
        for known in v.dependencies() {
            // Outputs and state derivatives depend on inputs and (Model Exchange) states;
            // calculated parameters, in Initialization Mode, on inputs and initial="exact"
            // variables (FMI 2.0.4 §2.2.8).
            let is_known = |k: &Var<S>| match v.causality() {
                Causality::CalculatedParameter => {
                    k.causality() == Causality::Input || k.get_initial() == Some(Initial::Exact)
                }
                _ => k.causality() == Causality::Input || is_state(k.name()),
            };
            if !vars.iter().any(|k| k.name() == *known && is_known(k)) {
                let what = match v.causality() {
                    Causality::CalculatedParameter => "an input or exact parameter",
                    _ => "an input or a continuous state",
                };
                return Err(format!("{} depends on {known}, which is not {what}", v.name()));
            }
        }
        if !v.dependencies().is_empty() && v.causality() == Causality::Local && !is_derivative {
            return Err(format!(
                "{}: only outputs, state derivatives and calculated parameters list dependencies",
                v.name()
            ));
        }
    }
    Ok(())
}

fn write_document<S: Model>(w: &mut Xml, generation_tool: &str) -> io::Result<()> {
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    let root: Attrs = vec![
        ("fmiVersion", "2.0".into()),
        ("modelName", S::MODEL_NAME.into()),
        ("guid", guid::<S>()),
        ("description", S::DESCRIPTION.into()),
        ("generationTool", generation_tool.into()),
        ("variableNamingConvention", "flat".into()),
        ("numberOfEventIndicators", S::EVENT_INDICATORS.len().to_string()),
    ];
    element(w, "fmiModelDescription", root, |w| {
        if S::MODEL_EXCHANGE {
            // No iteration inside the FMU: every equation is explicit.
            write_interface::<S>(w, "ModelExchange", &[("completedIntegratorStepNotNeeded", true)])?;
        }
        let variable_step = S::CAN_HANDLE_VARIABLE_COMMUNICATION_STEP_SIZE;
        write_interface::<S>(w, "CoSimulation", &[("canHandleVariableCommunicationStepSize", variable_step)])?;
        write_units(w, S::VARIABLES)?;
        write_type_definitions(w, S::VARIABLES, Standard::Fmi2)?;
        write_log_categories_and_experiment::<S>(w, "fmi2")?;
        write_variables::<S>(w)?;
        write_structure(w, S::VARIABLES, S::CONTINUOUS_STATES)
    })
}

/// `<TypeDefinitions>`: each enumeration type its variables declare, once (FMI 2.0: a
/// `<SimpleType>` holding an `<Enumeration>`; FMI 3.0: an `<EnumerationType>`).
pub(crate) fn write_type_definitions<S>(w: &mut Xml, vars: &[Var<S>], standard: Standard) -> io::Result<()> {
    let mut types: Vec<&crate::EnumerationType> = Vec::new();
    for of in vars.iter().filter_map(Var::enumeration_type) {
        if !types.iter().any(|t| t.name == of.name) {
            types.push(of);
        }
    }
    if types.is_empty() {
        return Ok(());
    }
    let items = |w: &mut Xml, of: &crate::EnumerationType| {
        of.items.iter().try_for_each(|item| {
            let mut attrs: Attrs = vec![("name", item.name.into()), ("value", item.value.to_string())];
            if !item.description.is_empty() {
                attrs.push(("description", item.description.into()));
            }
            empty(w, "Item", attrs)
        })
    };
    element(w, "TypeDefinitions", vec![], |w| {
        types.iter().try_for_each(|of| match standard {
            Standard::Fmi2 => element(w, "SimpleType", vec![("name", of.name.into())], |w| {
                element(w, "Enumeration", vec![], |w| items(w, of))
            }),
            Standard::Fmi3 => element(w, "EnumerationType", vec![("name", of.name.into())], |w| items(w, of)),
        })
    })
}

/// `<LogCategories>` and `<DefaultExperiment>`, the same in FMI 2.0 and 3.0 but for the status
/// names in the descriptions (`fmi2Error` or, with `prefix` "fmi3", `fmi3Error`).
pub(crate) fn write_log_categories_and_experiment<S: Model>(w: &mut Xml, prefix: &str) -> io::Result<()> {
    element(w, "LogCategories", vec![], |w| {
        for c in Category::ALL {
            let description = c.description().replace("fmi2", prefix);
            empty(w, "Category", vec![("name", c.name().into()), ("description", description)])?;
        }
        let all = "All categories above";
        empty(w, "Category", vec![("name", Category::LOG_ALL.into()), ("description", all.into())])
    })?;
    let e = S::DEFAULT_EXPERIMENT;
    let mut experiment: Attrs = vec![("startTime", format_real(e.start_time)), ("stopTime", format_real(e.stop_time))];
    experiment.extend(e.tolerance.map(|t| ("tolerance", format_real(t))));
    experiment.extend(e.step_size.map(|h| ("stepSize", format_real(h))));
    empty(w, "DefaultExperiment", experiment)
}

/// The `<CoSimulation>` or `<ModelExchange>` element: the model identifier, the interface's own
/// `flags`, then the capabilities the two declare alike.
fn write_interface<S: Model>(w: &mut Xml, interface: &str, flags: &[(&'static str, bool)]) -> io::Result<()> {
    let common = [
        ("canBeInstantiatedOnlyOncePerProcess", false),
        ("canNotUseMemoryManagementFunctions", true),
        ("canGetAndSetFMUstate", true),
        ("canSerializeFMUstate", true),
        ("providesDirectionalDerivative", S::PROVIDES_DIRECTIONAL_DERIVATIVE),
    ];
    let mut attrs: Attrs = vec![("modelIdentifier", S::MODEL_NAME.into())];
    attrs.extend(flags.iter().chain(&common).map(|&(name, b)| (name, b.to_string())));
    empty(w, interface, attrs)
}

/// SI base-unit exponents in the order kg, m, s, A, K, mol, cd, rad.
fn base_unit(unit: &str) -> Option<[i8; 8]> {
    Some(match unit {
        "1" => [0, 0, 0, 0, 0, 0, 0, 0],
        "kg" => [1, 0, 0, 0, 0, 0, 0, 0],
        "m" => [0, 1, 0, 0, 0, 0, 0, 0],
        "s" => [0, 0, 1, 0, 0, 0, 0, 0],
        "A" => [0, 0, 0, 1, 0, 0, 0, 0],
        "K" => [0, 0, 0, 0, 1, 0, 0, 0],
        "rad" => [0, 0, 0, 0, 0, 0, 0, 1],
        "Hz" | "1/s" => [0, 0, -1, 0, 0, 0, 0, 0],
        "m/s" => [0, 1, -1, 0, 0, 0, 0, 0],
        "m/s2" => [0, 1, -2, 0, 0, 0, 0, 0],
        "rad/s" => [0, 0, -1, 0, 0, 0, 0, 1],
        "rad/s2" => [0, 0, -2, 0, 0, 0, 0, 1],
        "N" => [1, 1, -2, 0, 0, 0, 0, 0],
        "N/m" => [1, 0, -2, 0, 0, 0, 0, 0],
        "N.s/m" => [1, 0, -1, 0, 0, 0, 0, 0],
        "N/A" | "V.s/m" => [1, 1, -2, -1, 0, 0, 0, 0],
        "V" => [1, 2, -3, -1, 0, 0, 0, 0],
        "V/m" => [1, 1, -3, -1, 0, 0, 0, 0],
        "V/(m.s)" => [1, 1, -4, -1, 0, 0, 0, 0],
        "Ohm" => [1, 2, -3, -2, 0, 0, 0, 0],
        "H" => [1, 2, -2, -2, 0, 0, 0, 0],
        "W" => [1, 2, -3, 0, 0, 0, 0, 0],
        "J" => [1, 2, -2, 0, 0, 0, 0, 0],
        "Wb" => [1, 2, -2, -1, 0, 0, 0, 0],
        "T" => [1, 0, -2, -1, 0, 0, 0, 0],
        "Pa" => [1, -1, -2, 0, 0, 0, 0, 0],
        "V/A" => [1, 2, -3, -2, 0, 0, 0, 0],
        "A/V" => [-1, -2, 3, 2, 0, 0, 0, 0],
        _ => return None,
    })
}

/// Every unit used, in order of first use; units outside the table are declared without a BaseUnit.
pub(crate) fn write_units<S>(w: &mut Xml, vars: &[Var<S>]) -> io::Result<()> {
    let mut units: Vec<&str> = Vec::new();
    for unit in vars.iter().filter_map(Var::get_unit) {
        if !units.contains(&unit) {
            units.push(unit);
        }
    }
    if units.is_empty() {
        return Ok(());
    }
    element(w, "UnitDefinitions", vec![], |w| {
        for unit in units {
            let Some(exponents) = base_unit(unit) else {
                empty(w, "Unit", vec![("name", unit.into())])?;
                continue;
            };
            element(w, "Unit", vec![("name", unit.into())], |w| {
                let names = ["kg", "m", "s", "A", "K", "mol", "cd", "rad"];
                let attrs = names.into_iter().zip(exponents).filter(|&(_, e)| e != 0).map(|(n, e)| (n, e.to_string()));
                empty(w, "BaseUnit", attrs.collect())
            })?;
        }
        Ok(())
    })
}

/// The 1-based position of `vars[index]` in FMI 2.0's `<ModelVariables>`, which leaves out the
/// variables of FMI 3.0's types: what FMI 2.0's `derivative` and `dependencies` count.
fn position<S>(vars: &[Var<S>], index: usize) -> usize {
    1 + vars[..index].iter().filter(|v| v.in_fmi2()).count()
}

fn write_variables<S: Model>(w: &mut Xml) -> io::Result<()> {
    let fresh = S::new();
    element(w, "ModelVariables", vec![], |w| {
        // Value references stay the table's indices: FMI 3.0's types leave gaps.
        for (vr, v) in S::VARIABLES.iter().enumerate().filter(|(_, v)| v.in_fmi2()) {
            let mut attrs: Attrs = vec![("name", v.name().into()), ("valueReference", vr.to_string())];
            attrs.extend(v.description().map(|d| ("description", d.into())));
            attrs.push(("causality", v.causality().as_str().into()));
            attrs.push(("variability", v.get_variability().as_str().into()));
            if v.initial_is_explicit() {
                attrs.extend(v.get_initial().map(|i| ("initial", i.as_str().into())));
            }
            element(w, "ScalarVariable", attrs, |w| {
                let mut typed: Attrs = Vec::new();
                typed.extend(v.enumeration_type().map(|of| ("declaredType", of.name.into())));
                typed.extend(v.get_unit().map(|u| ("unit", u.into())));
                typed.extend(v.get_min().map(|m| ("min", format_real(m))));
                typed.extend(v.get_max().map(|m| ("max", format_real(m))));
                if v.has_start() {
                    typed.push(("start", v.start_text(&fresh)));
                }
                if v.is_reinit() {
                    typed.push(("reinit", "true".into()));
                }
                // A state derivative names its state by 1-based index.
                if let Some(state) = state_of(v, S::VARIABLES, S::CONTINUOUS_STATES) {
                    typed.push(("derivative", position(S::VARIABLES, state).to_string()));
                }
                empty(w, v.var_type().as_str(), typed)
            })?;
        }
        Ok(())
    })
}

/// `<Outputs>` lists every output, `<Derivatives>` every state derivative, `<InitialUnknowns>`
/// the outputs with initial approx/calculated, the state derivatives and the calculated
/// parameters. Dependencies are the 1-based indices of the knowns named in `depends_on` (in
/// index order), written as `dependencies=""` (no dependence) when none. In
/// `<InitialUnknowns>`, where the states are unknowns themselves, only inputs and exact
/// parameters are knowns, and a state derivative is declared to depend on all of them.
fn write_structure<S>(w: &mut Xml, vars: &[Var<S>], states: &[(&str, &str)]) -> io::Result<()> {
    let is_derivative = |v: &Var<S>| states.iter().any(|&(_, dx)| dx == v.name());
    let known_at_init = |k: &Var<S>| k.causality() == Causality::Input || k.get_initial() == Some(Initial::Exact);
    let unknown = |w: &mut Xml, index: usize, v: &Var<S>| write_unknown(w, vars, index, v, |_| true);
    let initial_unknown = |w: &mut Xml, index: usize, v: &Var<S>| {
        // As FMI 3.0's (`describe3::write_structure`): on every known.
        let is_state = |name: &str| states.iter().any(|&(x, _)| x == name);
        if is_derivative(v) || is_state(v.name()) || v.dependencies().iter().any(|d| is_state(d)) {
            return empty(w, "Unknown", vec![("index", position(vars, index).to_string())]);
        }
        write_unknown(w, vars, index, v, known_at_init)
    };
    let fmi2 = |v: &Var<S>| v.in_fmi2();
    let outputs: Vec<_> =
        vars.iter().enumerate().filter(|(_, v)| v.causality() == Causality::Output && fmi2(v)).collect();
    let derivatives: Vec<_> =
        states.iter().filter_map(|&(_, dx)| vars.iter().enumerate().find(|(_, v)| v.name() == dx)).collect();
    let initial_unknowns: Vec<_> =
        vars.iter().enumerate().filter(|(_, v)| is_initial_unknown(v, states) && fmi2(v)).collect();
    element(w, "ModelStructure", vec![], |w| {
        if !outputs.is_empty() {
            element(w, "Outputs", vec![], |w| outputs.iter().try_for_each(|&(i, v)| unknown(w, i, v)))?;
        }
        if !derivatives.is_empty() {
            element(w, "Derivatives", vec![], |w| derivatives.iter().try_for_each(|&(i, v)| unknown(w, i, v)))?;
        }
        if !initial_unknowns.is_empty() {
            element(w, "InitialUnknowns", vec![], |w| {
                initial_unknowns.iter().try_for_each(|&(i, v)| initial_unknown(w, i, v))
            })?;
        }
        Ok(())
    })
}

/// One `<Unknown>` with the dependencies of `v` that `known` admits.
fn write_unknown<S>(
    w: &mut Xml,
    vars: &[Var<S>],
    index: usize,
    v: &Var<S>,
    known: impl Fn(&Var<S>) -> bool,
) -> io::Result<()> {
    let mut attrs: Attrs = vec![("index", position(vars, index).to_string())];
    let known = |k: &Var<S>| known(k) && k.in_fmi2();
    attrs.extend(dependency_attributes(vars, v, known, |j| position(vars, j)));
    empty(w, "Unknown", attrs)
}

pub(crate) fn element(
    w: &mut Xml,
    name: &str,
    attrs: Attrs,
    inner: impl FnOnce(&mut Xml) -> io::Result<()>,
) -> io::Result<()> {
    let attrs = attrs.iter().map(|(k, v)| (*k, v.as_str()));
    w.create_element(name).with_attributes(attrs).write_inner_content(inner)?;
    Ok(())
}

pub(crate) fn empty(w: &mut Xml, name: &str, attrs: Attrs) -> io::Result<()> {
    let attrs = attrs.iter().map(|(k, v)| (*k, v.as_str()));
    w.create_element(name).with_attributes(attrs).write_empty()?;
    Ok(())
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::ffi::testing::Toy;

    /// Checks that a model description of Toy begins with the XML declaration and the root
    /// element of `version`, and carries `token` (the GUID or instantiation token attribute).
    pub(crate) fn assert_toy_header(xml: &str, version: &str, token: &str) {
        let root = format!(
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription fmiVersion=\"{version}\" modelName=\"Toy\""
        );
        assert!(xml.starts_with(&root));
        assert!(xml.contains(token));
    }

    #[test]
    fn toy_description_has_the_fmi_shape() {
        let xml = model_description::<Toy>("test");
        assert_toy_header(&xml, "2.0", &format!("guid=\"{}\"", guid::<Toy>()));
        assert!(xml.contains("<ScalarVariable name=\"u\" valueReference=\"0\" causality=\"input\" variability=\"continuous\">\n      <Real unit=\"m\" start=\"0\"/>"));
        assert!(xml.contains("<ScalarVariable name=\"y\" valueReference=\"1\" causality=\"output\" variability=\"continuous\">\n      <Real unit=\"m\"/>"));
        assert!(xml.contains("<Real unit=\"1\" start=\"2\"/>"));
        assert!(xml.contains("<Boolean start=\"true\"/>"));
        assert!(xml.contains("<Unit name=\"1\">\n      <BaseUnit/>"));
        assert!(xml.contains("<Unknown index=\"2\" dependencies=\"\" dependenciesKind=\"\"/>"));
        assert_eq!(xml, model_description::<Toy>("test"), "byte-stable");
    }

    /// A slave with a calculated parameter `c = 2*k`, reported from Initialization Mode on.
    #[derive(Debug)]
    struct Calc {
        u: f64,
        k: f64,
    }

    type C = Var<Calc>;

    static CALC_VARS: [C; 4] = [
        C::real("u", Causality::Input, |s| s.u).set_real(|s, v| s.u = v),
        C::real("k", Causality::Parameter, |s| s.k).set_real(|s, v| s.k = v),
        C::real("y", Causality::Output, |s| s.u).depends_on(&["u"]),
        C::real("c", Causality::CalculatedParameter, |s| 2.0 * s.k).depends_on(&["k"]),
    ];

    impl Model for Calc {
        const MODEL_NAME: &'static str = "Calc";
        const DESCRIPTION: &'static str = "calculated parameter";
        const DEFAULT_EXPERIMENT: crate::DefaultExperiment =
            crate::DefaultExperiment { start_time: 0.0, stop_time: 1.0, step_size: Some(0.1), tolerance: None };
        const VARIABLES: &'static [Var<Self>] = &CALC_VARS;
        fn new() -> Self {
            Self { u: 0.0, k: 3.0 }
        }
        fn exit_initialization(&mut self, _: f64) -> Result<(), crate::ModelError> {
            Ok(())
        }
        fn do_step(&mut self, _: f64, _: f64) -> Result<(), crate::ModelError> {
            Ok(())
        }
        fn state_fields(&mut self, _: &mut crate::StateFields<'_>) {}
    }

    #[test]
    fn calculated_parameters_are_initial_unknowns_with_their_parameters_as_dependencies() {
        let xml = model_description::<Calc>("test");
        // Fixed, calculated (the default, so not written), no start value, not settable.
        assert!(xml.contains("<ScalarVariable name=\"c\" valueReference=\"3\" causality=\"calculatedParameter\" variability=\"fixed\">\n      <Real/>"), "{xml}");
        assert!(!CALC_VARS[3].has_start() && !CALC_VARS[3].is_settable());
        // In InitialUnknowns (only: it is not an output), depending on k (index 2).
        let initial = &xml[xml.find("<InitialUnknowns>").unwrap()..];
        assert!(initial.contains("<Unknown index=\"4\" dependencies=\"2\" dependenciesKind=\"dependent\"/>"), "{xml}");
        let outputs = &xml[xml.find("<Outputs>").unwrap()..xml.find("</Outputs>").unwrap()];
        assert!(
            outputs.contains("<Unknown index=\"3\" dependencies=\"1\"") && !outputs.contains("index=\"4\""),
            "{xml}"
        );
    }

    #[test]
    fn dependencies_must_be_knowns() {
        // An output depends on inputs only; a calculated parameter on inputs and exact parameters.
        static OUTPUT_ON_PARAMETER: [C; 2] = [
            C::real("k", Causality::Parameter, |s| s.k).set_real(|s, v| s.k = v),
            C::real("y", Causality::Output, |s| s.u).depends_on(&["k"]),
        ];
        static CALCULATED_ON_OUTPUT: [C; 2] = [
            C::real("y", Causality::Output, |s| s.u),
            C::real("c", Causality::CalculatedParameter, |s| s.k).depends_on(&["y"]),
        ];
        static LOCAL_WITH_DEPENDENCIES: [C; 2] = [
            C::real("u", Causality::Input, |s| s.u).set_real(|s, v| s.u = v),
            C::real("l", Causality::Local, |s| s.k).depends_on(&["u"]),
        ];
        for (table, why) in [
            (&OUTPUT_ON_PARAMETER, "y depends on k, which is not an input or a continuous state"),
            (&CALCULATED_ON_OUTPUT, "c depends on y, which is not an input or exact parameter"),
            (&LOCAL_WITH_DEPENDENCIES, "only outputs, state derivatives"),
        ] {
            let err = check_table(table, &[], &[]).unwrap_err();
            assert!(err.contains(why), "{err}");
        }
        // A state derivative may depend on inputs and states.
        static DERIVATIVE: [C; 3] = [
            C::real("u", Causality::Input, |s| s.u).set_real(|s, v| s.u = v),
            C::real("x", Causality::Output, |s| s.k).depends_on(&["x"]),
            C::real("der_x", Causality::Local, |s| s.k).depends_on(&["x", "u"]),
        ];
        assert_eq!(check_table(&DERIVATIVE, &[("x", "der_x")], &[]), Ok(()));
        assert!(check_table(&DERIVATIVE, &[], &[]).is_err(), "without the state, x is no known");
    }

    #[test]
    fn base_units_are_consistent() {
        // V·A = W and N·m = J: the exponent table must agree with itself.
        let add = |a: [i8; 8], b: [i8; 8]| std::array::from_fn::<i8, 8, _>(|i| a[i] + b[i]);
        let u = |s| base_unit(s).unwrap();
        assert_eq!(add(u("V"), u("A")), u("W"));
        assert_eq!(add(u("N"), u("m")), u("J"));
        assert_eq!(add(u("Ohm"), u("A")), u("V"));
        assert_eq!(add(u("N/A"), u("A")), u("N"));
        // The PID gains: V/m times m is V, V/(m.s) times s is V/m, V.s/m over s is V/m.
        assert_eq!(add(u("V/m"), u("m")), u("V"));
        assert_eq!(add(u("V/(m.s)"), u("s")), u("V/m"));
        assert_eq!(add(u("V/m"), u("s")), u("V.s/m"));
    }
}
