//! What the host reads from an FMI 3.0 `modelDescription.xml`: identity
//! (`instantiationToken`), the interfaces present and their capability flags, default
//! experiment, log categories, every variable (typed elements, `<Clock>` included) with
//! causality, variability, start values and `derivative`, and the number of continuous states
//! and event indicators from `<ModelStructure>`.

use std::collections::BTreeMap;

use crate::model_description::{Attrs, Shared, Tag, attributes, start_boolean, start_number, walk};
pub use crate::model_description::{Causality, DefaultExperiment, Variability};

/// The element a variable is declared with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum VarType {
    Float32,
    Float64,
    Int8,
    UInt8,
    Int16,
    UInt16,
    Int32,
    UInt32,
    Int64,
    UInt64,
    Boolean,
    String,
    Binary,
    Enumeration,
    Clock,
}

impl VarType {
    pub const ALL: [VarType; 15] = [
        Self::Float32,
        Self::Float64,
        Self::Int8,
        Self::UInt8,
        Self::Int16,
        Self::UInt16,
        Self::Int32,
        Self::UInt32,
        Self::Int64,
        Self::UInt64,
        Self::Boolean,
        Self::String,
        Self::Binary,
        Self::Enumeration,
        Self::Clock,
    ];

    /// The element name (also the `fmi3Get`/`fmi3Set` suffix; Enumeration uses Int64's).
    pub const fn name(self) -> &'static str {
        match self {
            Self::Float32 => "Float32",
            Self::Float64 => "Float64",
            Self::Int8 => "Int8",
            Self::UInt8 => "UInt8",
            Self::Int16 => "Int16",
            Self::UInt16 => "UInt16",
            Self::Int32 => "Int32",
            Self::UInt32 => "UInt32",
            Self::Int64 => "Int64",
            Self::UInt64 => "UInt64",
            Self::Boolean => "Boolean",
            Self::String => "String",
            Self::Binary => "Binary",
            Self::Enumeration => "Enumeration",
            Self::Clock => "Clock",
        }
    }

    fn from_element(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|t| t.name() == name)
    }

    /// The type whose `fmi3Get`/`fmi3Set` functions access a variable of this type
    /// (Enumerations are accessed with the Int64 functions).
    pub const fn access(self) -> Self {
        match self {
            Self::Enumeration => Self::Int64,
            t => t,
        }
    }
}

/// One variable (FMI 3.0 has no `ScalarVariable`: the type is the element).
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    pub name: String,
    pub value_reference: u32,
    pub var_type: VarType,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<String>,
    /// The `start` attribute as written.
    pub start: Option<String>,
    pub min: Option<String>,
    pub max: Option<String>,
    /// `derivative`: the value reference of the variable this one is the derivative of.
    pub derivative: Option<u32>,
    /// `intervalVariability` of a `<Clock>`.
    pub interval_variability: Option<String>,
    /// `declaredType`: an Enumeration's type (in `ModelDescription3::enumerations`).
    pub declared_type: Option<String>,
    /// The `<Dimension>` children of an array (empty for a scalar).
    pub dimensions: Vec<Dimension>,
}

/// One `<Dimension>` of an array variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dimension {
    /// `start`: a fixed size.
    Fixed(u64),
    /// `valueReference`: the size is that structural parameter's (or constant's) value.
    Of(u32),
}

impl Variable {
    pub fn start_f64(&self) -> Option<f64> {
        start_number(self.start.as_deref())
    }

    /// The start values of an array (or of a scalar, one), as numbers; none that do not parse.
    pub fn starts_f64(&self) -> Vec<f64> {
        let texts = self.start.as_deref().unwrap_or("").split_whitespace();
        texts.map(|t| if t == "true" { Ok(1.0) } else if t == "false" { Ok(0.0) } else { t.parse() }).collect::<Result<_, _>>().unwrap_or_default()
    }

    pub fn start_i32(&self) -> Option<i32> {
        start_number(self.start.as_deref())
    }

    pub fn start_bool(&self) -> Option<bool> {
        start_boolean(self.start.as_deref())
    }

    /// Parameters and inputs that are not constants and not clocks: what an importer may set.
    pub fn is_settable(&self) -> bool {
        matches!(self.causality, Causality::Parameter | Causality::Input | Causality::StructuralParameter)
            && self.variability != Variability::Constant
            && self.var_type != VarType::Clock
    }
}

/// The three FMI 3.0 interfaces an FMU may declare.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Kind {
    ModelExchange,
    CoSimulation,
    ScheduledExecution,
}

impl Kind {
    pub const ALL: [Kind; 3] = [Self::ModelExchange, Self::CoSimulation, Self::ScheduledExecution];

    pub const fn element(self) -> &'static str {
        match self {
            Self::ModelExchange => "ModelExchange",
            Self::CoSimulation => "CoSimulation",
            Self::ScheduledExecution => "ScheduledExecution",
        }
    }
}

/// The parts of an FMI 3.0 model description the host uses.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ModelDescription3 {
    pub fmi_version: String,
    pub model_name: String,
    pub instantiation_token: String,
    /// The attributes of each interface element present (its capability flags and
    /// `modelIdentifier`).
    pub interfaces: BTreeMap<Kind, Attrs>,
    pub default_experiment: DefaultExperiment,
    pub log_categories: Vec<String>,
    pub variables: Vec<Variable>,
    /// `<ContinuousStateDerivative>` elements of `<ModelStructure>`, in order (value references).
    pub state_derivatives: Vec<u32>,
    /// Number of `<EventIndicator>` elements of `<ModelStructure>`.
    pub number_of_event_indicators: usize,
    /// The item values of each `<EnumerationType>` of `<TypeDefinitions>`, by name.
    pub enumerations: BTreeMap<String, Vec<i64>>,
}

impl ModelDescription3 {
    /// A value that is no item of Enumeration variable `v`'s type (one above the largest).
    pub fn enumeration_non_item(&self, v: &Variable) -> Option<i64> {
        let items = self.enumerations.get(v.declared_type.as_deref()?)?;
        items.iter().max().map(|max| max + 1)
    }

    pub fn has(&self, kind: Kind) -> bool {
        self.interfaces.contains_key(&kind)
    }

    /// A boolean capability flag of an interface element (FMI default: false; false if the
    /// element is absent).
    pub fn flag(&self, kind: Kind, name: &str) -> bool {
        self.interfaces.get(&kind).and_then(|a| a.get(name)).is_some_and(|v| v == "true")
    }

    /// `maxOutputDerivativeOrder` of `<CoSimulation>` (default 0).
    pub fn max_output_derivative_order(&self) -> u32 {
        self.interfaces
            .get(&Kind::CoSimulation)
            .and_then(|a| a.get("maxOutputDerivativeOrder"))
            .and_then(|v| v.trim().parse().ok())
            .unwrap_or(0)
    }

    /// The `modelIdentifier` (the binary's name): the first interface element's.
    pub fn model_identifier(&self) -> Option<&str> {
        self.interfaces.values().find_map(|a| a.get("modelIdentifier")).map(String::as_str)
    }

    /// The number of continuous states: the elements of the `<ContinuousStateDerivative>`s
    /// (else of the variables with a `derivative` attribute), an array counting its elements at
    /// the structural parameters' start values.
    pub fn number_of_states(&self) -> usize {
        if self.state_derivatives.is_empty() {
            self.variables.iter().filter(|v| v.derivative.is_some()).map(|v| self.count(v)).sum()
        } else {
            self.state_derivatives.iter().map(|&vr| self.by_vr(vr).map_or(1, |v| self.count(v))).sum()
        }
    }

    /// The values a get or set of `v` passes: 1 for a scalar, an array's element count (its
    /// dimensions' product, each a fixed size or a structural parameter's start value).
    pub fn count(&self, v: &Variable) -> usize {
        v.dimensions
            .iter()
            .map(|d| match *d {
                Dimension::Fixed(n) => n as usize,
                Dimension::Of(vr) => {
                    self.by_vr(vr).and_then(|p| p.start.as_deref()).and_then(|s| s.trim().parse().ok()).unwrap_or(0)
                }
            })
            .product()
    }

    /// A value per element of `v` to set it to: its start values, or 0 where they are not
    /// numbers or not one per element.
    pub fn start_values(&self, v: &Variable) -> Vec<f64> {
        let starts = v.starts_f64();
        if starts.len() == self.count(v) { starts } else { vec![0.0; self.count(v)] }
    }

    /// The values of `vrs` in one get or set: each variable's [`Self::count`] (1 for an unknown one).
    pub fn count_of(&self, vrs: &[u32]) -> usize {
        vrs.iter().map(|&vr| self.by_vr(vr).map_or(1, |v| self.count(v))).sum()
    }

    /// Whether a variable is an array: then a get or set of it passes its elements.
    pub fn has_arrays(&self) -> bool {
        self.variables.iter().any(|v| !v.dimensions.is_empty())
    }

    /// The continuous states in the order of `<ContinuousStateDerivative>`: the variables the
    /// derivatives' `derivative` attributes name (`None` where that is missing).
    pub fn states(&self) -> Vec<Option<&Variable>> {
        self.state_derivatives
            .iter()
            .map(|&d| self.by_vr(d).and_then(|v| v.derivative).and_then(|s| self.by_vr(s)))
            .collect()
    }

    /// The communication step the host uses: the default experiment's, else 1e-3.
    pub fn step_size(&self) -> f64 {
        self.default_experiment.step_size.filter(|h| h.is_finite() && *h > 0.0).unwrap_or(1e-3)
    }

    pub fn of_type(&self, t: VarType) -> impl Iterator<Item = &Variable> {
        self.variables.iter().filter(move |v| v.var_type == t)
    }

    /// Variables accessed by `fmi3Get<t>`/`fmi3Set<t>`.
    pub fn accessed_by(&self, t: VarType) -> impl Iterator<Item = &Variable> {
        self.variables.iter().filter(move |v| v.var_type.access() == t && v.var_type != VarType::Clock)
    }

    pub fn by_name(&self, name: &str) -> Option<&Variable> {
        self.variables.iter().find(|v| v.name == name)
    }

    pub fn by_vr(&self, vr: u32) -> Option<&Variable> {
        self.variables.iter().find(|v| v.value_reference == vr)
    }

    /// The input clocks.
    pub fn input_clocks(&self) -> impl Iterator<Item = &Variable> {
        self.of_type(VarType::Clock).filter(|v| v.causality == Causality::Input)
    }

    /// The largest value reference declared, for making up unknown ones.
    pub fn max_value_reference(&self) -> u32 {
        self.variables.iter().map(|v| v.value_reference).max().unwrap_or(0)
    }
}

/// FMI 3.0 `variability`; the default is `continuous` for Float32/Float64, else `discrete`.
fn variability(s: Option<&str>, t: VarType) -> Result<Variability, String> {
    match s {
        None if matches!(t, VarType::Float32 | VarType::Float64) => Ok(Variability::Continuous),
        None => Ok(Variability::Discrete),
        Some(s) => Variability::parse(s),
    }
}

fn value_reference(a: &Attrs, key: &str, what: &str) -> Result<Option<u32>, String> {
    a.get(key)
        .map(|v| v.trim().parse().map_err(|_| format!("{what}: {key} \"{v}\" is not a value reference")))
        .transpose()
}

/// Parses an FMI 3.0 model description. Unknown elements are ignored.
pub fn parse(xml: &str) -> Result<ModelDescription3, String> {
    let mut shared = Shared::default();
    let mut md = ModelDescription3::default();
    let (mut in_variables, mut in_structure) = (false, false);
    let mut enumeration: Option<String> = None;
    // Depth inside a variable element (its children, e.g. <Dimension>, are not variables).
    let mut in_variable = 0usize;
    walk(xml, |tag| {
        let (name, element, is_empty) = match tag {
            Tag::End(name) => {
                if !shared.end(&name) {
                    match name.as_str() {
                        "ModelVariables" => in_variables = false,
                        "ModelStructure" => in_structure = false,
                        _ if in_variable > 0 => in_variable -= 1,
                        _ => {}
                    }
                }
                return Ok(());
            }
            Tag::Start { name, element, is_empty } => (name, element, is_empty),
        };
        if in_variable > 0 {
            // A `<Dimension>` directly inside the variable element.
            if in_variable == 1 && name == "Dimension" {
                let a = attributes(&element)?;
                let dimension = match (a.get("start"), value_reference(&a, "valueReference", "a <Dimension>")?) {
                    (Some(start), None) => Dimension::Fixed(
                        start.trim().parse().map_err(|_| format!("a <Dimension> start \"{start}\" is not a size"))?,
                    ),
                    (None, Some(vr)) => Dimension::Of(vr),
                    _ => return Err("a <Dimension> has exactly one of start and valueReference".into()),
                };
                if let Some(v) = md.variables.last_mut() {
                    v.dimensions.push(dimension);
                }
            }
            if !is_empty {
                in_variable += 1;
            }
            return Ok(());
        }
        if shared.start(&name, &element, is_empty)? {
            return Ok(());
        }
        match name.as_str() {
            "ModelExchange" | "CoSimulation" | "ScheduledExecution" => {
                let kind = Kind::ALL.into_iter().find(|k| k.element() == name).unwrap_or(Kind::CoSimulation);
                md.interfaces.insert(kind, attributes(&element)?);
            }
            "ModelVariables" => in_variables = !is_empty,
            "ModelStructure" => in_structure = !is_empty,
            // <TypeDefinitions>: an <EnumerationType name> and its <Item value>s.
            "EnumerationType" if !in_variables => {
                let a = attributes(&element)?;
                enumeration = a.get("name").cloned();
                if let Some(type_name) = &enumeration {
                    md.enumerations.entry(type_name.clone()).or_default();
                }
            }
            "Item" if !in_variables => {
                let a = attributes(&element)?;
                if let (Some(type_name), Some(value)) = (&enumeration, a.get("value")) {
                    let value = value.trim().parse().map_err(|_| format!("item value {value:?} is not an integer"))?;
                    md.enumerations.entry(type_name.clone()).or_default().push(value);
                }
            }
            "ContinuousStateDerivative" | "EventIndicator" if in_structure => {
                let a = attributes(&element)?;
                let vr = value_reference(&a, "valueReference", &name)?
                    .ok_or_else(|| format!("a <{name}> has no valueReference"))?;
                if name == "EventIndicator" {
                    md.number_of_event_indicators += 1;
                } else {
                    md.state_derivatives.push(vr);
                }
            }
            element_name if in_variables => {
                let Some(var_type) = VarType::from_element(element_name) else {
                    return Err(format!("unknown variable element <{element_name}>"));
                };
                if !is_empty {
                    in_variable = 1;
                }
                let mut a = attributes(&element)?;
                let var_name = a.remove("name").ok_or_else(|| format!("a <{element_name}> has no name"))?;
                let vr = value_reference(&a, "valueReference", &var_name)?
                    .ok_or_else(|| format!("{var_name} has no valueReference"))?;
                md.variables.push(Variable {
                    value_reference: vr,
                    var_type,
                    causality: Causality::parse(a.get("causality").map(String::as_str), true)?,
                    variability: variability(a.get("variability").map(String::as_str), var_type)?,
                    initial: a.remove("initial"),
                    start: a.remove("start"),
                    min: a.remove("min"),
                    max: a.remove("max"),
                    derivative: value_reference(&a, "derivative", &var_name)?,
                    interval_variability: a.remove("intervalVariability"),
                    declared_type: a.remove("declaredType"),
                    dimensions: Vec::new(),
                    name: var_name,
                });
            }
            _ => {}
        }
        Ok(())
    })?;
    (md.fmi_version, md.model_name, md.instantiation_token) = shared.identity("instantiationToken")?;
    md.default_experiment = shared.default_experiment;
    md.log_categories = shared.log_categories;
    if md.interfaces.is_empty() {
        return Err("no <ModelExchange>, <CoSimulation> or <ScheduledExecution> element".into());
    }
    Ok(md)
}

#[cfg(test)]
mod tests {
    use super::*;

    const XML: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Plant" instantiationToken="{abc}" variableNamingConvention="flat">
  <ModelExchange modelIdentifier="Plant" canGetAndSetFMUState="true" providesDirectionalDerivatives="true"/>
  <CoSimulation modelIdentifier="Plant" hasEventMode="true" canSerializeFMUState="true"/>
  <LogCategories>
    <Category name="logStatusError" description="errors"/>
    <Category name="logCalls"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.002"/>
  <ModelVariables>
    <Float64 name="time" valueReference="9" causality="independent" variability="continuous"/>
    <Float64 name="u" valueReference="0" causality="input" start="1.5"/>
    <Float64 name="x" valueReference="1" causality="output"/>
    <Float64 name="der(x)" valueReference="2" derivative="1"/>
    <Int32 name="n" valueReference="3" causality="parameter" variability="fixed" min="1" max="9" start="3"/>
    <Boolean name="on" valueReference="4" causality="parameter" variability="tunable" start="true"/>
    <Float64 name="a" valueReference="5" causality="parameter" variability="fixed" start="2">
      <Dimension start="2"/>
    </Float64>
    <Clock name="tick" valueReference="6" causality="input" intervalVariability="fixed"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1"/>
    <ContinuousStateDerivative valueReference="2"/>
    <InitialUnknown valueReference="1"/>
    <EventIndicator valueReference="1"/>
  </ModelStructure>
</fmiModelDescription>"#;

    /// Dimensions fixed or by a structural parameter; counts at the start values, the states'
    /// count an array state's elements.
    #[test]
    fn reads_dimensions_and_counts_elements() {
        let md = parse(
            r#"<fmiModelDescription fmiVersion="3.0" modelName="S" instantiationToken="t">
            <ModelExchange modelIdentifier="S"/>
            <ModelVariables>
              <UInt64 name="n" valueReference="1" causality="structuralParameter" variability="fixed" start="3"/>
              <Float64 name="A" valueReference="2" causality="parameter" start="1 0 0 0 1 0">
                <Dimension valueReference="1"/><Dimension start="2"/>
              </Float64>
              <Float64 name="x" valueReference="3"><Dimension valueReference="1"/></Float64>
              <Float64 name="der(x)" valueReference="4" derivative="3"><Dimension valueReference="1"/></Float64>
              <Float64 name="k" valueReference="5" causality="parameter" start="2"/>
            </ModelVariables>
            <ModelStructure><ContinuousStateDerivative valueReference="4"/></ModelStructure>
            </fmiModelDescription>"#,
        )
        .unwrap();
        let a = md.by_name("A").unwrap();
        assert_eq!(a.dimensions, [Dimension::Of(1), Dimension::Fixed(2)]);
        assert_eq!((md.count(a), md.start_values(a)), (6, vec![1.0, 0.0, 0.0, 0.0, 1.0, 0.0]));
        assert_eq!(md.count(md.by_name("k").unwrap()), 1);
        assert_eq!(md.count_of(&[2, 5, 3]), 6 + 1 + 3);
        assert_eq!(md.number_of_states(), 3);
        assert!(md.has_arrays());
        assert_eq!(md.variables.len(), 5, "a <Dimension> is no variable");
        assert!(parse(&XML.replace(r#"<Dimension start="2"/>"#, r#"<Dimension start="2" valueReference="3"/>"#)).is_err());
    }

    #[test]
    fn reads_identity_interfaces_and_experiment() {
        let md = parse(XML).unwrap();
        assert_eq!(
            (md.fmi_version.as_str(), md.model_name.as_str(), md.instantiation_token.as_str()),
            ("3.0", "Plant", "{abc}")
        );
        assert!(md.has(Kind::ModelExchange) && md.has(Kind::CoSimulation) && !md.has(Kind::ScheduledExecution));
        assert_eq!(md.model_identifier(), Some("Plant"));
        assert!(md.flag(Kind::CoSimulation, "hasEventMode"));
        assert!(md.flag(Kind::ModelExchange, "providesDirectionalDerivatives"));
        assert!(!md.flag(Kind::CoSimulation, "providesDirectionalDerivatives"), "flags are per interface");
        assert!(!md.flag(Kind::ScheduledExecution, "canGetAndSetFMUState"), "absent interface: false");
        assert_eq!(md.max_output_derivative_order(), 0);
        assert_eq!(md.log_categories, ["logStatusError", "logCalls"]);
        assert_eq!(md.default_experiment.stop_time, Some(1.0));
        assert_eq!(md.step_size(), 0.002);
        assert_eq!((md.number_of_states(), md.number_of_event_indicators), (1, 1));
        assert_eq!(md.states()[0].map(|v| v.name.as_str()), Some("x"));
    }

    #[test]
    fn reads_every_variable_with_fmi3_defaults() {
        let md = parse(XML).unwrap();
        let names: Vec<_> = md.variables.iter().map(|v| (v.name.as_str(), v.value_reference, v.var_type)).collect();
        assert_eq!(
            names,
            [
                ("time", 9, VarType::Float64),
                ("u", 0, VarType::Float64),
                ("x", 1, VarType::Float64),
                ("der(x)", 2, VarType::Float64),
                ("n", 3, VarType::Int32),
                ("on", 4, VarType::Boolean),
                ("a", 5, VarType::Float64),
                ("tick", 6, VarType::Clock),
            ],
            "a <Dimension> child is not a variable"
        );
        let u = md.by_name("u").unwrap();
        assert_eq!((u.causality, u.variability, u.start_f64()), (Causality::Input, Variability::Continuous, Some(1.5)));
        let n = md.by_name("n").unwrap();
        assert_eq!((n.start_i32(), n.min.as_deref(), n.max.as_deref()), (Some(3), Some("1"), Some("9")));
        assert_eq!(md.by_name("on").unwrap().start_bool(), Some(true));
        let d = md.by_name("der(x)").unwrap();
        assert_eq!((d.causality, d.variability, d.derivative), (Causality::Local, Variability::Continuous, Some(1)));
        let tick = md.by_name("tick").unwrap();
        assert_eq!((tick.variability, tick.interval_variability.as_deref()), (Variability::Discrete, Some("fixed")));
        assert_eq!(md.input_clocks().count(), 1);
        assert!(u.is_settable() && n.is_settable() && !d.is_settable() && !tick.is_settable());
        assert_eq!(md.accessed_by(VarType::Float64).count(), 5);
        assert_eq!(md.accessed_by(VarType::Clock).count(), 0, "clocks are not read with the typed functions");
        assert_eq!(md.max_value_reference(), 9);
        let b =
            parse(&XML.replace(r#"causality="parameter" variability="tunable""#, r#"causality="parameter""#)).unwrap();
        assert_eq!(b.by_name("on").unwrap().variability, Variability::Discrete, "non-float default: discrete");
    }

    #[test]
    fn rejects_what_it_cannot_use() {
        assert!(parse("<nothing/>").unwrap_err().contains("fmiModelDescription"));
        assert!(parse(&XML.replace("instantiationToken=\"{abc}\"", "")).unwrap_err().contains("instantiationToken"));
        assert!(parse(&XML.replace("valueReference=\"3\"", "valueReference=\"three\"")).unwrap_err().contains("three"));
        assert!(parse(&XML.replace("<Int32 ", "<Real ").replace("</Int32>", "")).unwrap_err().contains("<Real>"));
        let none = XML
            .replace(r#"<ModelExchange modelIdentifier="Plant" canGetAndSetFMUState="true" providesDirectionalDerivatives="true"/>"#, "")
            .replace(r#"<CoSimulation modelIdentifier="Plant" hasEventMode="true" canSerializeFMUState="true"/>"#, "");
        assert!(parse(&none).unwrap_err().contains("no <ModelExchange>"));
        assert!(parse(&XML.replace("causality=\"input\" start", "causality=\"sideways\" start")).is_err());
        assert!(parse("<fmiModelDescription").is_err());
    }
}
