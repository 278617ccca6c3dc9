//! What the host reads from `modelDescription.xml`: identity, capabilities, default experiment,
//! log categories and every `ScalarVariable`.

use std::collections::BTreeMap;

pub use crate::model_description::{Causality, DefaultExperiment, Variability};
use crate::model_description::{Attrs, Shared, Tag, attributes, start_boolean, start_number, walk};

/// The type element of a `ScalarVariable`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
    String,
    Enumeration,
}

impl VarType {
    pub const fn name(self) -> &'static str {
        match self {
            Self::Real => "Real",
            Self::Integer => "Integer",
            Self::Boolean => "Boolean",
            Self::String => "String",
            Self::Enumeration => "Enumeration",
        }
    }
}

/// One `ScalarVariable`.
#[derive(Debug, Clone, PartialEq)]
pub struct ScalarVariable {
    pub name: String,
    pub value_reference: u32,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<String>,
    pub var_type: VarType,
    /// The `start` attribute as written.
    pub start: Option<String>,
    pub min: Option<String>,
    pub max: Option<String>,
    /// The `derivative` attribute of a Real: the 1-based index of the variable this one is the
    /// derivative of (so this variable is a state derivative, that one a continuous state).
    pub derivative: Option<u32>,
}

impl ScalarVariable {
    pub fn start_real(&self) -> Option<f64> {
        start_number(self.start.as_deref())
    }

    pub fn start_integer(&self) -> Option<i32> {
        start_number(self.start.as_deref())
    }

    pub fn start_boolean(&self) -> Option<bool> {
        start_boolean(self.start.as_deref())
    }

    /// Parameters and inputs, the variables an importer may ever set (not constants).
    pub fn is_settable(&self) -> bool {
        matches!(self.causality, Causality::Parameter | Causality::Input) && self.variability != Variability::Constant
    }

    /// Settable before initialization ends although not a parameter or input (§4.2.4, the
    /// table's footnotes 1 and 3): a variable with a start value, variability other than
    /// constant and `initial = "exact"` (Instantiated and InitializationMode) or `"approx"`
    /// (Instantiated only; `in_initialization_mode` false), e.g. an output that is a state with
    /// its initial value. The independent variable has no start value, so is never one.
    pub fn settable_before_initialization(&self, in_initialization_mode: bool) -> bool {
        let initial = match self.initial.as_deref() {
            Some("exact") => true,
            Some("approx") => !in_initialization_mode,
            _ => false,
        };
        initial
            && self.start.is_some()
            && self.variability != Variability::Constant
            && self.causality != Causality::Independent
    }
}

/// The parts of a model description the host uses.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ModelDescription {
    pub fmi_version: String,
    pub model_name: String,
    pub guid: String,
    /// `modelIdentifier` of `<CoSimulation>`; `None` if the FMU is not for co-simulation.
    pub model_identifier: Option<String>,
    /// Attributes of `<CoSimulation>` (capability flags).
    pub co_simulation: BTreeMap<String, String>,
    /// Whether the FMU also declares `<ModelExchange>` (then `fmuType = fmi2ModelExchange` is
    /// a valid argument of `fmi2Instantiate`).
    pub model_exchange: bool,
    /// Attributes of `<ModelExchange>` (capability flags).
    pub model_exchange_flags: BTreeMap<String, String>,
    /// `numberOfEventIndicators` of `<fmiModelDescription>` (default 0).
    pub number_of_event_indicators: usize,
    pub default_experiment: DefaultExperiment,
    pub log_categories: Vec<String>,
    pub variables: Vec<ScalarVariable>,
}

impl ModelDescription {
    /// A boolean capability flag of `<CoSimulation>` (FMI default: false).
    pub fn flag(&self, name: &str) -> bool {
        self.co_simulation.get(name).is_some_and(|v| v == "true")
    }

    /// A boolean capability flag of `<ModelExchange>` (FMI default: false).
    pub fn me_flag(&self, name: &str) -> bool {
        self.model_exchange_flags.get(name).is_some_and(|v| v == "true")
    }

    /// The number of continuous states: the number of variables with a `derivative` attribute.
    pub fn number_of_states(&self) -> usize {
        self.variables.iter().filter(|v| v.derivative.is_some()).count()
    }

    /// The continuous states (the variables the `derivative` attributes point to), in the
    /// order of their derivatives; `None` for an index that names no variable.
    pub fn states(&self) -> Vec<Option<&ScalarVariable>> {
        self.variables
            .iter()
            .filter_map(|v| v.derivative)
            .map(|k| (k as usize).checked_sub(1).and_then(|i| self.variables.get(i)))
            .collect()
    }

    /// `maxOutputDerivativeOrder` (FMI default 0).
    pub fn max_output_derivative_order(&self) -> u32 {
        self.co_simulation.get("maxOutputDerivativeOrder").and_then(|v| v.parse().ok()).unwrap_or(0)
    }

    /// The communication step the host uses: the default experiment's, else 1e-3.
    pub fn step_size(&self) -> f64 {
        self.default_experiment.step_size.filter(|h| h.is_finite() && *h > 0.0).unwrap_or(1e-3)
    }

    pub fn of_type(&self, t: VarType) -> impl Iterator<Item = &ScalarVariable> {
        self.variables.iter().filter(move |v| v.var_type == t)
    }

    pub fn by_name(&self, name: &str) -> Option<&ScalarVariable> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// The largest value reference declared, for making up unknown ones.
    pub fn max_value_reference(&self) -> u32 {
        self.variables.iter().map(|v| v.value_reference).max().unwrap_or(0)
    }

    /// Whether `vr` is declared with type `t`.
    /// Whether `vr` is a variable accessed with `t`'s functions (FMI 2.0 §2.2.7: an
    /// Enumeration with the Integer ones).
    pub fn has(&self, vr: u32, t: VarType) -> bool {
        let accessed = |v: &ScalarVariable| if v.var_type == VarType::Enumeration { VarType::Integer } else { v.var_type };
        self.variables.iter().any(|v| v.value_reference == vr && accessed(v) == t)
    }
}

/// Parses a model description. Unknown elements are ignored.
pub fn parse(xml: &str) -> Result<ModelDescription, String> {
    let mut shared = Shared::default();
    let mut md = ModelDescription::default();
    // The ScalarVariable being read: its attributes, until its type element is seen.
    let mut open: Option<Attrs> = None;
    walk(xml, |tag| {
        let (name, element, is_empty) = match tag {
            Tag::End(name) => {
                if !shared.end(&name) && name == "ScalarVariable" {
                    if let Some(attrs) = open.take() {
                        return Err(format!("ScalarVariable {:?} has no type element", attrs.get("name")));
                    }
                }
                return Ok(());
            }
            Tag::Start { name, element, is_empty } => (name, element, is_empty),
        };
        if shared.start(&name, &element, is_empty)? {
            return Ok(());
        }
        match name.as_str() {
            "CoSimulation" => md.co_simulation = attributes(&element)?,
            "ModelExchange" => {
                md.model_exchange = true;
                md.model_exchange_flags = attributes(&element)?;
            }
            "ScalarVariable" => {
                if is_empty {
                    return Err("a ScalarVariable has no type element".into());
                }
                open = Some(attributes(&element)?);
            }
            type_name @ ("Real" | "Integer" | "Boolean" | "String" | "Enumeration") => {
                let Some(sv) = open.take() else { return Ok(()) };
                let var_type = match type_name {
                    "Real" => VarType::Real,
                    "Integer" => VarType::Integer,
                    "Boolean" => VarType::Boolean,
                    "String" => VarType::String,
                    _ => VarType::Enumeration,
                };
                let mut t = attributes(&element)?;
                let var_name = sv.get("name").cloned().ok_or("a ScalarVariable has no name")?;
                let vr = sv.get("valueReference").ok_or_else(|| format!("{var_name} has no valueReference"))?;
                md.variables.push(ScalarVariable {
                    value_reference: vr.trim().parse().map_err(|_| format!("{var_name}: valueReference \"{vr}\""))?,
                    causality: Causality::parse(sv.get("causality").map(String::as_str), false)?,
                    variability: Variability::parse(sv.get("variability").map_or("continuous", String::as_str))?,
                    initial: sv.get("initial").cloned(),
                    var_type,
                    start: t.remove("start"),
                    min: t.remove("min"),
                    max: t.remove("max"),
                    derivative: match t.remove("derivative") {
                        None => None,
                        Some(d) => Some(d.trim().parse().map_err(|_| format!("{var_name}: derivative \"{d}\""))?),
                    },
                    name: var_name,
                });
            }
            _ => {}
        }
        Ok(())
    })?;
    (md.fmi_version, md.model_name, md.guid) = shared.identity("guid")?;
    md.number_of_event_indicators = match shared.optional("numberOfEventIndicators") {
        None => 0,
        Some(n) => n.trim().parse().map_err(|_| format!("numberOfEventIndicators=\"{n}\" is not a count"))?,
    };
    md.default_experiment = shared.default_experiment;
    md.log_categories = shared.log_categories;
    md.model_identifier = md.co_simulation.get("modelIdentifier").cloned();
    Ok(md)
}

#[cfg(test)]
mod tests {
    use super::*;

    const XML: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Gain" guid="{1234}" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="Gain" canGetAndSetFMUstate="true" providesDirectionalDerivative="false"/>
  <LogCategories>
    <Category name="logStatusError" description="errors"/>
    <Category name="logCalls"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="2" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="0" causality="input">
      <Real unit="m" start="1.5"/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="1" causality="output" variability="discrete" description="a &lt;b&gt;">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="n" valueReference="2" causality="parameter" variability="fixed">
      <Integer min="1" max="9" start="3"/>
    </ScalarVariable>
    <ScalarVariable name="on" valueReference="3" causality="parameter" variability="tunable">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="k" valueReference="4">
      <Real start="2"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure><Outputs><Unknown index="2"/></Outputs></ModelStructure>
</fmiModelDescription>"#;

    #[test]
    fn reads_identity_capabilities_and_experiment() {
        let md = parse(XML).unwrap();
        assert_eq!((md.fmi_version.as_str(), md.model_name.as_str(), md.guid.as_str()), ("2.0", "Gain", "{1234}"));
        assert_eq!(md.model_identifier.as_deref(), Some("Gain"));
        assert!(!md.model_exchange);
        let both =
            parse(&XML.replace("<CoSimulation", "<ModelExchange modelIdentifier=\"Gain\"/>\n  <CoSimulation")).unwrap();
        assert!(both.model_exchange && both.model_identifier.as_deref() == Some("Gain"));
        assert!(!both.me_flag("providesDirectionalDerivative") && md.number_of_event_indicators == 0);
        let me = parse(
            &XML.replace(
                "<CoSimulation",
                "<ModelExchange modelIdentifier=\"Gain\" providesDirectionalDerivative=\"true\"/>\n  <CoSimulation",
            )
            .replace("variableNamingConvention", "numberOfEventIndicators=\"2\" variableNamingConvention")
            .replace("<Real start=\"2\"/>", "<Real derivative=\"2\"/>"),
        )
        .unwrap();
        assert!(me.me_flag("providesDirectionalDerivative") && me.number_of_event_indicators == 2);
        assert_eq!(me.number_of_states(), 1);
        assert_eq!(me.states()[0].map(|v| v.name.as_str()), Some("y"));
        assert_eq!(md.number_of_states(), 0);
        assert!(md.flag("canGetAndSetFMUstate"));
        assert!(!md.flag("providesDirectionalDerivative"));
        assert!(!md.flag("canSerializeFMUstate"), "absent flags are false");
        assert_eq!(md.max_output_derivative_order(), 0);
        assert_eq!(md.log_categories, ["logStatusError", "logCalls"]);
        assert_eq!(md.default_experiment.stop_time, Some(2.0));
        assert_eq!(md.step_size(), 0.01);
    }

    #[test]
    fn reads_every_scalar_variable_with_fmi_defaults() {
        let md = parse(XML).unwrap();
        let names: Vec<_> = md.variables.iter().map(|v| (v.name.as_str(), v.value_reference, v.var_type)).collect();
        assert_eq!(
            names,
            [
                ("u", 0, VarType::Real),
                ("y", 1, VarType::Real),
                ("n", 2, VarType::Integer),
                ("on", 3, VarType::Boolean),
                ("k", 4, VarType::Real)
            ]
        );
        let u = md.by_name("u").unwrap();
        assert_eq!(
            (u.causality, u.variability, u.start_real()),
            (Causality::Input, Variability::Continuous, Some(1.5))
        );
        let n = md.by_name("n").unwrap();
        assert_eq!((n.start_integer(), n.min.as_deref(), n.max.as_deref()), (Some(3), Some("1"), Some("9")));
        assert_eq!(md.by_name("on").unwrap().start_boolean(), Some(true));
        let k = md.by_name("k").unwrap();
        assert_eq!((k.causality, k.variability), (Causality::Local, Variability::Continuous), "FMI defaults");
        assert!(md.by_name("y").unwrap().start.is_none());
        assert!(u.is_settable() && n.is_settable() && !k.is_settable());
        assert_eq!(md.max_value_reference(), 4);
        assert!(md.has(2, VarType::Integer) && !md.has(2, VarType::Real));
    }

    #[test]
    fn rejects_what_it_cannot_use() {
        assert!(parse("<nothing/>").unwrap_err().contains("fmiModelDescription"));
        let no_type = XML.replace("<Real/>", "");
        assert!(parse(&no_type).unwrap_err().contains("no type element"));
        let bad_vr = XML.replace("valueReference=\"4\"", "valueReference=\"four\"");
        assert!(parse(&bad_vr).unwrap_err().contains("valueReference"));
        assert!(parse(&XML.replace("guid=\"{1234}\"", "")).unwrap_err().contains("guid"));
        let structural = XML.replace("causality=\"input\"", "causality=\"structuralParameter\"");
        assert!(parse(&structural).unwrap_err().contains("unknown causality"), "FMI 3.0's causality only");
        assert!(parse("<fmiModelDescription").is_err());
    }
}
