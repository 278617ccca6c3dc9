//! The closed loop as SSP 1.0 packages, written by `cargo xtask package` next to the FMUs:
//! `target/fmu/ClosedLoop.ssp` (RoadProfile, AdrcController, VcmQuarterCar) and
//! `target/fmu/ClosedLoopPid.ssp` (the same loop with PidController), and the same two of the
//! FMI 3.0 FMUs in `target/fmu/fmi3/`: the interface is the same in both standards (names,
//! causalities, SSP types), so the SSD is too; only `resources/` differs.
//!
//! Each package is `SystemStructure.ssd` plus the three FMUs under `resources/`. The SSD is one
//! flat system that the SSP 1.0 schema accepts and that every importer tried here reads:
//!
//! - `name` and `version="1.0"` on the root (libcosim requires both);
//! - components `road`, `controller`, `plant` with `type="application/x-fmu-sharedlibrary"`
//!   (OMSimulator) and a typed connector (`ssc:Real`, ...) for every input and output of the FMU
//!   (but the plant's later outputs, `measured_displacement`, `stop_force`, `driver_voltage` and
//!   `friction_force`,
//!   see `NOT_CONNECTORS`), types read from the
//!   model description (libcosim and ecos refuse untyped connectors);
//! - the three connections component to component (libcosim supports no system connectors);
//! - the scenario as one inline parameter set named `step` per component (the reference 20 mm
//!   step on a flat road at the 1 ms sample time): FMU variable names, as SSP 1.0 prescribes for
//!   FMU components; ecos collects sets across components by this name, libcosim takes the first
//!   set of each component. The controller's `reference` is bound as a start value and is not a
//!   connector: fmpy.ssp drives every declared input from its connector, which starts at 0;
//! - a `DefaultExperiment` (0 to 1 s) with libcosim's fixed-step annotation
//!   (`com.opensimulationplatform`, base step 1 ms) and, on the system, OMSimulator's fixed-step
//!   master annotation (`org.openmodelica`, 1 ms).
//!
//! The archive is deterministic, like the FMUs.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

use quick_xml::Writer;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};
use quick_xml::{Reader, XmlVersion};

use crate::archive::write_zip;
use crate::{DynError, project_root};

/// The communication step the controllers assume (their default `sample_time`).
const STEP: f64 = 0.001;
const STOP: f64 = 1.0;
/// The reference scenario: a 20 mm body step on a flat road.
const SCENARIO: &str = "step";
const SETPOINT: f64 = 0.02;
const ROAD_PROFILE: i64 = 0;

/// One package: its file stem, the controller FMU in it.
const SYSTEMS: [(&str, &str); 2] = [("ClosedLoop", "AdrcController"), ("ClosedLoopPid", "PidController")];

/// (component, FMU) of every package; the controller is filled in per package.
const ROAD: (&str, &str) = ("road", "RoadProfile");
const PLANT: (&str, &str) = ("plant", "VcmQuarterCar");

/// (start element, start connector, end element, end connector).
const CONNECTIONS: [(&str, &str, &str, &str); 3] = [
    ("road", "road_height", "plant", "road_height"),
    ("plant", "body_displacement", "controller", "measured_displacement"),
    ("controller", "voltage", "plant", "voltage"),
];

/// Inputs that are bound as start values instead of being connectors.
const BOUND_INPUTS: [&str; 1] = ["reference"];

/// Outputs that are not connectors: the plant's sensor reading and its limits' outputs, added
/// after the packages' interface was published, so that a user's replacement plant with that
/// interface (the paper's loop reads `body_displacement`) still fits the package; fmpy.ssp reads
/// every connector.
const NOT_CONNECTORS: [(&str, &str); 4] = [
    ("plant", "measured_displacement"),
    ("plant", "stop_force"),
    ("plant", "driver_voltage"),
    ("plant", "friction_force"),
];

/// Every FMU a package holds.
pub const COMPONENTS: [&str; 4] = [ROAD.1, SYSTEMS[0].1, SYSTEMS[1].1, PLANT.1];

/// A parameter value of the scenario.
#[derive(Debug, Clone, Copy)]
enum Value {
    Real(f64),
    Integer(i64),
}

/// Writes every package into `fmu_dir` (which must hold the FMUs) and returns their paths.
pub fn package(fmu_dir: &Path) -> Result<Vec<PathBuf>, DynError> {
    let mut written = Vec::new();
    for (stem, controller) in SYSTEMS {
        let components = [ROAD, ("controller", controller), PLANT];
        let ssd = system_structure(stem, &components)?;
        let mut fmus = Vec::new();
        for (_, id) in components {
            let path = fmu_dir.join(format!("{id}.fmu"));
            fmus.push((
                format!("resources/{id}.fmu"),
                fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?,
            ));
        }
        let mut entries: Vec<(String, &[u8])> = vec![("SystemStructure.ssd".into(), ssd.as_bytes())];
        entries.extend(fmus.iter().map(|(name, data)| (name.clone(), data.as_slice())));
        let path = fmu_dir.join(format!("{stem}.ssp"));
        write_zip(&path, &entries).map_err(|e| format!("{}: {e}", path.display()))?;
        println!("{}", path.display());
        written.push(path);
    }
    Ok(written)
}

/// The scenario's parameter values of one component.
fn parameters(component: &str) -> Vec<(&'static str, Value)> {
    match component {
        "road" => vec![("profile", Value::Integer(ROAD_PROFILE))],
        "controller" => vec![("reference", Value::Real(SETPOINT)), ("sample_time", Value::Real(STEP))],
        _ => vec![],
    }
}

/// Inputs and outputs of an FMU, with their FMI type names, in model-description order.
fn interface(id: &str) -> Result<Vec<(String, String, String)>, DynError> {
    let path = project_root().join("modelDescription").join(format!("{id}.xml"));
    let xml = fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut reader = Reader::from_str(&xml);
    let mut variables = Vec::new();
    let mut current: Option<BTreeMap<String, String>> = None;
    loop {
        let element = match reader.read_event()? {
            Event::Start(e) | Event::Empty(e) => e,
            Event::End(e) if e.name().as_ref() == "ScalarVariable" => {
                current = None;
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        let mut attrs = BTreeMap::new();
        for attr in element.attributes() {
            let attr = attr?;
            let key = attr.key.as_ref().to_owned();
            attrs.insert(key, attr.normalized_value(XmlVersion::Implicit1_0)?.into_owned());
        }
        match element.name().as_ref() {
            "ScalarVariable" => current = Some(attrs),
            name @ ("Real" | "Integer" | "Boolean" | "String") => {
                if let Some(v) = current.take() {
                    let causality = v.get("causality").cloned().unwrap_or_default();
                    if causality == "input" || causality == "output" {
                        let ty = name.to_owned();
                        variables.push((v["name"].clone(), causality, ty));
                    }
                }
            }
            _ => {}
        }
    }
    if variables.is_empty() {
        return Err(format!("{}: no inputs or outputs found", path.display()).into());
    }
    Ok(variables)
}

type Xml = Writer<Vec<u8>>;

fn start(w: &mut Xml, name: &str, attrs: &[(&str, &str)]) -> Result<(), DynError> {
    w.write_event(Event::Start(BytesStart::new(name).with_attributes(attrs.iter().copied())))?;
    Ok(())
}

fn end(w: &mut Xml, name: &str) -> Result<(), DynError> {
    w.write_event(Event::End(BytesEnd::new(name)))?;
    Ok(())
}

fn empty(w: &mut Xml, name: &str, attrs: &[(&str, &str)]) -> Result<(), DynError> {
    w.write_event(Event::Empty(BytesStart::new(name).with_attributes(attrs.iter().copied())))?;
    Ok(())
}

fn is_identifier(name: &str) -> bool {
    let mut chars = name.chars();
    chars.next().is_some_and(|c| c.is_ascii_alphabetic()) && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// `SystemStructure.ssd` of the package `name` with `components` (component name, FMU id).
fn system_structure(name: &str, components: &[(&str, &str)]) -> Result<String, DynError> {
    let step = STEP.to_string();
    let stop = STOP.to_string();
    let mut interfaces = BTreeMap::new();
    for (component, id) in components {
        if !is_identifier(component) {
            return Err(format!("component name {component:?} is not identifier-safe").into());
        }
        interfaces.insert(*component, interface(id)?);
    }
    for (a, ac, b, bc) in CONNECTIONS {
        for (element, connector, kind) in [(a, ac, "output"), (b, bc, "input")] {
            let found =
                interfaces.get(element).is_some_and(|vars| vars.iter().any(|(n, k, _)| n == connector && k == kind));
            if !found {
                return Err(format!("{name}: {element}.{connector} is not an {kind} of the FMU").into());
            }
        }
    }

    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    start(
        &mut w,
        "ssd:SystemStructureDescription",
        &[
            ("xmlns:ssc", "http://ssp-standard.org/SSP1/SystemStructureCommon"),
            ("xmlns:ssd", "http://ssp-standard.org/SSP1/SystemStructureDescription"),
            ("xmlns:ssv", "http://ssp-standard.org/SSP1/SystemStructureParameterValues"),
            ("xmlns:osp", "http://opensimulationplatform.com/SSP/OSPAnnotations"),
            ("xmlns:oms", "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd"),
            ("version", "1.0"),
            ("name", name),
            ("generationTool", concat!("vcm-adrc xtask ", env!("CARGO_PKG_VERSION"))),
        ],
    )?;
    start(
        &mut w,
        "ssd:System",
        &[
            ("name", name),
            (
                "description",
                "Active suspension closed loop: road -> plant, plant body_displacement -> controller, controller voltage -> plant",
            ),
        ],
    )?;
    start(&mut w, "ssd:Elements", &[])?;
    for (component, id) in components {
        let source = format!("resources/{id}.fmu");
        start(
            &mut w,
            "ssd:Component",
            &[("name", component), ("type", "application/x-fmu-sharedlibrary"), ("source", &source)],
        )?;
        start(&mut w, "ssd:Connectors", &[])?;
        for (variable, kind, ty) in &interfaces[component] {
            if kind == "input" && BOUND_INPUTS.contains(&variable.as_str())
                || NOT_CONNECTORS.contains(&(*component, variable.as_str()))
            {
                continue;
            }
            start(&mut w, "ssd:Connector", &[("name", variable), ("kind", kind)])?;
            empty(&mut w, &format!("ssc:{ty}"), &[])?;
            end(&mut w, "ssd:Connector")?;
        }
        end(&mut w, "ssd:Connectors")?;
        let values = parameters(component);
        if !values.is_empty() {
            start(&mut w, "ssd:ParameterBindings", &[])?;
            start(&mut w, "ssd:ParameterBinding", &[])?;
            start(&mut w, "ssd:ParameterValues", &[])?;
            start(&mut w, "ssv:ParameterSet", &[("version", "1.0"), ("name", SCENARIO)])?;
            start(&mut w, "ssv:Parameters", &[])?;
            for (parameter, value) in values {
                start(&mut w, "ssv:Parameter", &[("name", parameter)])?;
                match value {
                    Value::Real(v) => empty(&mut w, "ssv:Real", &[("value", &v.to_string())])?,
                    Value::Integer(v) => empty(&mut w, "ssv:Integer", &[("value", &v.to_string())])?,
                }
                end(&mut w, "ssv:Parameter")?;
            }
            end(&mut w, "ssv:Parameters")?;
            end(&mut w, "ssv:ParameterSet")?;
            end(&mut w, "ssd:ParameterValues")?;
            end(&mut w, "ssd:ParameterBinding")?;
            end(&mut w, "ssd:ParameterBindings")?;
        }
        end(&mut w, "ssd:Component")?;
    }
    end(&mut w, "ssd:Elements")?;
    start(&mut w, "ssd:Connections", &[])?;
    for (a, ac, b, bc) in CONNECTIONS {
        empty(
            &mut w,
            "ssd:Connection",
            &[("startElement", a), ("startConnector", ac), ("endElement", b), ("endConnector", bc)],
        )?;
    }
    end(&mut w, "ssd:Connections")?;
    start(&mut w, "ssd:Annotations", &[])?;
    start(&mut w, "ssc:Annotation", &[("type", "org.openmodelica")])?;
    start(&mut w, "oms:Annotations", &[])?;
    start(&mut w, "oms:SimulationInformation", &[])?;
    empty(&mut w, "oms:FixedStepMaster", &[("description", "oms-ma"), ("stepSize", &step)])?;
    end(&mut w, "oms:SimulationInformation")?;
    end(&mut w, "oms:Annotations")?;
    end(&mut w, "ssc:Annotation")?;
    end(&mut w, "ssd:Annotations")?;
    end(&mut w, "ssd:System")?;
    start(&mut w, "ssd:DefaultExperiment", &[("startTime", "0"), ("stopTime", &stop)])?;
    start(&mut w, "ssd:Annotations", &[])?;
    start(&mut w, "ssc:Annotation", &[("type", "com.opensimulationplatform")])?;
    start(&mut w, "osp:Algorithm", &[])?;
    empty(&mut w, "osp:FixedStepAlgorithm", &[("baseStepSize", &step)])?;
    end(&mut w, "osp:Algorithm")?;
    end(&mut w, "ssc:Annotation")?;
    end(&mut w, "ssd:Annotations")?;
    end(&mut w, "ssd:DefaultExperiment")?;
    end(&mut w, "ssd:SystemStructureDescription")?;
    let mut xml = String::from_utf8(w.into_inner())?;
    xml.push('\n');
    Ok(xml)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_system_structure_is_wired_as_the_loop() {
        let ssd = system_structure("ClosedLoop", &[ROAD, ("controller", "AdrcController"), PLANT]).unwrap();
        assert!(ssd.contains(r#"startElement="plant" startConnector="body_displacement" endElement="controller" endConnector="measured_displacement""#));
        assert!(ssd.contains(r#"<ssd:Connector name="voltage" kind="input">"#));
        assert!(!ssd.contains(r#"<ssd:Connector name="reference""#));
        assert!(ssd.contains(r#"<osp:FixedStepAlgorithm baseStepSize="0.001"/>"#));
        assert_eq!(ssd.matches(r#"type="application/x-fmu-sharedlibrary""#).count(), 3);
    }

    #[test]
    fn names_must_be_identifiers() {
        assert!(is_identifier("road_1"));
        assert!(!is_identifier("1road") && !is_identifier("road.x") && !is_identifier(""));
    }
}
