//! SSP 1.0 systems (docs/system.md): `SystemStructure.ssd` and the FMUs it names, inside
//! one reproducible archive (the zip rules of [`crate::package`]).
//!
//! A system is written against the FMUs' own model descriptions, read from the FMU files:
//! every connection must join an output of the start element to an input of the end
//! element of the same type, and every parameter binding must name a parameter (or input)
//! of its component with a value of its type. A mistake is an error naming the component,
//! the variable and what is wrong, never an SSD that a master rejects at run time.

use std::collections::BTreeMap;
use std::fmt::Write;
use std::io::{Cursor, Read};
use std::path::{Path, PathBuf};

use model_description::xml::{escape, real};

use crate::connections::{closed_loop_connections, loop_connections, Connection};
use crate::package::write_zip;

/// A variable of an FMU as its modelDescription.xml declares it.
#[derive(Clone, Debug, PartialEq)]
pub struct FmuVariable {
    pub name: String,
    pub causality: String,
    /// `Real`, `Integer`, `Boolean`, `String` or `Enumeration`.
    pub var_type: String,
    /// For an enumeration: its items (name, value).
    pub items: Vec<(String, i32)>,
    /// The start value as the model description writes it, if any.
    pub start: Option<String>,
}

/// The variables of an FMU archive.
pub fn fmu_variables(fmu: &[u8]) -> Result<Vec<FmuVariable>, String> {
    let mut zip = zip::ZipArchive::new(Cursor::new(fmu)).map_err(|e| format!("not a zip archive: {e}"))?;
    let mut xml = String::new();
    zip.by_name("modelDescription.xml")
        .map_err(|e| format!("no modelDescription.xml: {e}"))?
        .read_to_string(&mut xml)
        .map_err(|e| format!("modelDescription.xml: {e}"))?;
    let doc = roxmltree::Document::parse(&xml).map_err(|e| format!("modelDescription.xml: {e}"))?;
    let mut types: BTreeMap<String, Vec<(String, i32)>> = BTreeMap::new();
    for t in doc.descendants().filter(|n| n.has_tag_name("SimpleType")) {
        let items = t
            .descendants()
            .filter(|n| n.has_tag_name("Item"))
            .filter_map(|i| Some((i.attribute("name")?.to_string(), i.attribute("value")?.parse().ok()?)))
            .collect();
        types.insert(t.attribute("name").unwrap_or_default().to_string(), items);
    }
    let mut out = Vec::new();
    for v in doc.descendants().filter(|n| n.has_tag_name("ScalarVariable")) {
        let Some(ty) = v.children().find(|c| c.is_element()) else { continue };
        let var_type = ty.tag_name().name().to_string();
        let items = ty.attribute("declaredType").and_then(|d| types.get(d)).cloned().unwrap_or_default();
        out.push(FmuVariable {
            name: v.attribute("name").unwrap_or_default().to_string(),
            causality: v.attribute("causality").unwrap_or("local").to_string(),
            var_type,
            items,
            start: ty.attribute("start").map(str::to_string),
        });
    }
    Ok(out)
}

/// A parameter value of an SSD parameter binding, in SSP 1.0's own types. There is no
/// enumeration value: libcosim and ecos ignore FMI 2 Enumeration variables, so a binding
/// of one would be dropped there; a system needs such a setting as the FMU's start value
/// (docs/system.md, "One system in every master").
#[derive(Clone, Debug, PartialEq)]
pub enum ParamValue {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
}

/// One FMU of a system.
#[derive(Clone, Debug)]
pub struct Component {
    pub name: &'static str,
    /// The FMU file to put into the archive as `resources/<file name>`.
    pub fmu: PathBuf,
    pub bindings: Vec<(&'static str, ParamValue)>,
}

/// A system: its components, connections, system input connectors (name, type),
/// default experiment (start, stop) [s] and communication step [s].
#[derive(Clone, Debug)]
pub struct System {
    pub name: &'static str,
    pub description: String,
    pub components: Vec<Component>,
    pub connections: Vec<Connection>,
    pub inputs: Vec<(&'static str, &'static str)>,
    pub experiment: (f64, f64),
    /// SSP 1.0's DefaultExperiment has no step: it is written as libcosim's (OSP's)
    /// annotation, which libcosim takes when no step is given (without it libcosimpy's
    /// `from_ssp_file(path)` crashed, measured); fmpy ignores it.
    pub step_size: f64,
}

fn find<'a>(vars: &'a [FmuVariable], component: &str, name: &str) -> Result<&'a FmuVariable, String> {
    vars.iter()
        .find(|v| v.name == name)
        .ok_or_else(|| format!("{component}: the FMU has no variable {name:?}"))
}

fn connector_type(v: &FmuVariable) -> &'static str {
    match v.var_type.as_str() {
        "Real" => "<ssc:Real/>",
        "Boolean" => "<ssc:Boolean/>",
        "String" => "<ssc:String/>",
        // Enumerations go through the FMI Integer functions in every master used here.
        _ => "<ssc:Integer/>",
    }
}

fn binding_value(c: &str, v: &FmuVariable, value: &ParamValue) -> Result<String, String> {
    if v.var_type == "Enumeration" {
        return Err(format!(
            "{c}.{} is an Enumeration, which libcosim and ecos do not apply: build the FMU with it as \
             its start value instead of binding it",
            v.name
        ));
    }
    let bad = || format!("{c}.{}: a {} cannot be bound to {value:?}", v.name, v.var_type);
    Ok(match (v.var_type.as_str(), value) {
        ("Real", ParamValue::Real(x)) if x.is_finite() => format!("<ssv:Real value=\"{}\"/>", real(*x)),
        ("Integer", ParamValue::Integer(i)) => format!("<ssv:Integer value=\"{i}\"/>"),
        ("Boolean", ParamValue::Boolean(b)) => format!("<ssv:Boolean value=\"{b}\"/>"),
        ("String", ParamValue::String(t)) => format!("<ssv:String value=\"{}\"/>", escape(t)),
        _ => return Err(bad()),
    })
}

/// The name of every component's inline parameter set: one name, so that a master that
/// applies sets by name (ecos, one set per call) applies them all in one call.
pub const PARAMETER_SET: &str = "parameters";

/// `name` as an identifier (OMSimulator refuses other system names): `-` and any other
/// character outside `[A-Za-z0-9_]` become `_`.
pub fn identifier(name: &str) -> String {
    name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '_' { c } else { '_' }).collect()
}

/// The `SystemStructure.ssd` of `system`, whose components' variables are `vars` (by
/// component name). Every connection and binding is checked against them.
pub fn ssd_xml(system: &System, vars: &BTreeMap<&str, Vec<FmuVariable>>) -> Result<String, String> {
    let var_of = |element: &str, name: &str| -> Result<&FmuVariable, String> {
        let v = vars.get(element).ok_or_else(|| format!("no component {element:?} in {}", system.name))?;
        find(v, element, name)
    };
    // Connections: output -> input of the same type (or a system input -> an input).
    for c in &system.connections {
        let end = var_of(c.end.0, c.end.1)?;
        if end.causality != "input" {
            return Err(format!(
                "{}.{} is a {}, not an input: it cannot end a connection",
                c.end.0, c.end.1, end.causality
            ));
        }
        let start_type = if c.start.0.is_empty() {
            let (_, ty) = system
                .inputs
                .iter()
                .find(|(n, _)| *n == c.start.1)
                .ok_or_else(|| format!("{}: no system input {:?}", system.name, c.start.1))?;
            ty.to_string()
        } else {
            let start = var_of(c.start.0, c.start.1)?;
            if start.causality != "output" {
                return Err(format!(
                    "{}.{} is a {}, not an output: it cannot start a connection",
                    c.start.0, c.start.1, start.causality
                ));
            }
            start.var_type.clone()
        };
        if start_type != end.var_type {
            return Err(format!(
                "{}.{} ({start_type}) -> {}.{} ({}): the types differ",
                c.start.0, c.start.1, c.end.0, c.end.1, end.var_type
            ));
        }
    }
    let mut x = String::new();
    let _ = writeln!(x, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>");
    let _ = writeln!(
        x,
        "<ssd:SystemStructureDescription xmlns:ssc=\"http://ssp-standard.org/SSP1/SystemStructureCommon\" \
xmlns:ssd=\"http://ssp-standard.org/SSP1/SystemStructureDescription\" \
xmlns:ssv=\"http://ssp-standard.org/SSP1/SystemStructureParameterValues\" \
xmlns:osp=\"http://opensimulationplatform.com/SSP/OSPAnnotations\" \
xmlns:oms=\"https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd\" \
version=\"1.0\" name=\"{}\" description=\"{}\" generationTool=\"{}\">",
        identifier(system.name),
        escape(&system.description),
        escape(aerobot_variables::GENERATION_TOOL)
    );
    let _ = writeln!(x, "  <ssd:System name=\"{}\">", identifier(system.name));
    if !system.inputs.is_empty() {
        let _ = writeln!(x, "    <ssd:Connectors>");
        for (name, ty) in &system.inputs {
            let _ = writeln!(
                x,
                "      <ssd:Connector name=\"{}\" kind=\"input\"><ssc:{ty}/></ssd:Connector>",
                escape(name)
            );
        }
        let _ = writeln!(x, "    </ssd:Connectors>");
    }
    let _ = writeln!(x, "    <ssd:Elements>");
    for c in &system.components {
        let v = &vars[c.name];
        let file = fmu_file_name(c)?;
        let _ = writeln!(
            x,
            "      <ssd:Component name=\"{}\" type=\"application/x-fmu-sharedlibrary\" source=\"resources/{}\">",
            escape(c.name),
            escape(&file)
        );
        // Connectors: every output (a master records them all) and the connected inputs.
        // An unconnected input is no connector: fmpy's master would drive it with 0 and
        // override its start value (z_target's binding).
        let connected = |name: &str| system.connections.iter().any(|k| k.end == (c.name, name));
        let _ = writeln!(x, "        <ssd:Connectors>");
        for var in v
            .iter()
            .filter(|var| var.causality == "output" || (var.causality == "input" && connected(&var.name)))
        {
            let _ = writeln!(
                x,
                "          <ssd:Connector name=\"{}\" kind=\"{}\">{}</ssd:Connector>",
                escape(&var.name),
                var.causality,
                connector_type(var)
            );
        }
        let _ = writeln!(x, "        </ssd:Connectors>");
        if !c.bindings.is_empty() {
            let _ = writeln!(x, "        <ssd:ParameterBindings>\n          <ssd:ParameterBinding>\n            <ssd:ParameterValues>");
            let _ = writeln!(x, "              <ssv:ParameterSet version=\"1.0\" name=\"{PARAMETER_SET}\">\n                <ssv:Parameters>");
            for (name, value) in &c.bindings {
                let var = find(v, c.name, name)?;
                if !matches!(var.causality.as_str(), "parameter" | "input") {
                    return Err(format!(
                        "{}.{name} is a {}: only parameters and inputs can be bound",
                        c.name, var.causality
                    ));
                }
                let _ = writeln!(
                    x,
                    "                  <ssv:Parameter name=\"{}\">{}</ssv:Parameter>",
                    escape(name),
                    binding_value(c.name, var, value)?
                );
            }
            let _ = writeln!(x, "                </ssv:Parameters>\n              </ssv:ParameterSet>");
            let _ = writeln!(x, "            </ssd:ParameterValues>\n          </ssd:ParameterBinding>\n        </ssd:ParameterBindings>");
        }
        let _ = writeln!(x, "      </ssd:Component>");
    }
    let _ = writeln!(x, "    </ssd:Elements>");
    let _ = writeln!(x, "    <ssd:Connections>");
    for c in &system.connections {
        let start = if c.start.0.is_empty() {
            String::new()
        } else {
            format!("startElement=\"{}\" ", escape(c.start.0))
        };
        let _ = writeln!(
            x,
            "      <ssd:Connection {start}startConnector=\"{}\" endElement=\"{}\" endConnector=\"{}\"/>",
            escape(c.start.1),
            escape(c.end.0),
            escape(c.end.1)
        );
    }
    let _ = writeln!(x, "    </ssd:Connections>");
    // The step where OMSimulator reads it: its importer refuses a system without its
    // annotation (and falls back to a 1 ms step without the step). The tolerances are the
    // ones OMSimulator writes for a fixed-step system; they serve only algebraic loops.
    let _ = writeln!(
        x,
        "    <ssd:Annotations>\n      <ssc:Annotation type=\"org.openmodelica\">\n        <oms:Annotations>\n          \
<oms:SimulationInformation>\n            <oms:FixedStepMaster description=\"oms-ma\" stepSize=\"{}\" \
absoluteTolerance=\"0.0001\" relativeTolerance=\"0.0001\"/>\n          </oms:SimulationInformation>\n        \
</oms:Annotations>\n      </ssc:Annotation>\n    </ssd:Annotations>",
        real(system.step_size)
    );
    let _ = writeln!(x, "  </ssd:System>");
    let _ = writeln!(
        x,
        "  <ssd:DefaultExperiment startTime=\"{}\" stopTime=\"{}\">\n    <ssd:Annotations>\n      \
<ssc:Annotation type=\"com.opensimulationplatform\">\n        <osp:Algorithm>\n          \
<osp:FixedStepAlgorithm baseStepSize=\"{}\"/>\n        </osp:Algorithm>\n      </ssc:Annotation>\n    \
</ssd:Annotations>\n  </ssd:DefaultExperiment>",
        real(system.experiment.0),
        real(system.experiment.1),
        real(system.step_size)
    );
    let _ = writeln!(x, "</ssd:SystemStructureDescription>");
    Ok(x)
}

fn fmu_file_name(c: &Component) -> Result<String, String> {
    c.fmu
        .file_name()
        .and_then(|n| n.to_str())
        .map(str::to_string)
        .ok_or_else(|| format!("{}: {} has no file name", c.name, c.fmu.display()))
}

/// The archive's files: `SystemStructure.ssd` and `resources/<fmu>` for each component.
pub fn archive_files(system: &System) -> Result<BTreeMap<String, Vec<u8>>, String> {
    let mut files = BTreeMap::new();
    let mut vars = BTreeMap::new();
    for c in &system.components {
        let bytes = std::fs::read(&c.fmu).map_err(|e| format!("{}: {}: {e}", c.name, c.fmu.display()))?;
        vars.insert(c.name, fmu_variables(&bytes).map_err(|e| format!("{}: {e}", c.fmu.display()))?);
        let path = format!("resources/{}", fmu_file_name(c)?);
        if files.insert(path.clone(), bytes).is_some() {
            return Err(format!("{}: two components bring {path}", system.name));
        }
    }
    files.insert("SystemStructure.ssd".into(), ssd_xml(system, &vars)?.into_bytes());
    Ok(files)
}

/// Writes `system` to `out` (reproducible bytes, through a temporary file renamed into
/// place). Returns the size in bytes.
pub fn write_ssp(system: &System, out: &Path) -> Result<u64, String> {
    write_zip(&archive_files(system)?, out)
}

// --- the systems fmu-build writes ------------------------------------------------------

/// One design point's systems: its aerobot FMU and preset, the planet's name in the
/// environment FMU, the controller's deadband and lead, and the target altitude.
pub struct Flight {
    /// The system name prefix (`nevada` -> `nevada-closed-loop.ssp`).
    pub name: &'static str,
    pub preset: &'static str,
    pub aerobot_fmu: &'static str,
    /// The environment FMU of this planet in `<target>/fmu/` and its planet item.
    pub environment_fmu: &'static str,
    pub planet: &'static str,
    /// The controller FMU in `<target>/fmu/`.
    pub controller_fmu: &'static str,
    pub deadband: f64,
    pub lead_time: f64,
    pub z_target: f64,
    /// The release [s after the aerobot preset's time 0, `start_utc` on Earth]. The
    /// systems start at time 0 (ecos and OMSimulator start there whatever the SSD says):
    /// on Earth the release instant is bound as `start_utc` on every component that keeps
    /// time; on Venus it must be 0.
    pub release_after: f64,
    /// The default experiment's length [s].
    pub duration: f64,
    /// The communication step a master gets from the SSD [s] (docs/system.md).
    pub step_size: f64,
}

/// The two flights (docs/system.md: why these targets, deadbands and leads).
pub const FLIGHTS: &[Flight] = &[
    Flight {
        name: "nevada",
        preset: "presets/nevada.toml",
        aerobot_fmu: "aerobot.fmu",
        environment_fmu: "environment.fmu",
        planet: "Earth",
        controller_fmu: crate::controller::FMU_FILE,
        deadband: 100.0,
        lead_time: 600.0,
        // Released at 19:45 UTC, 7 h after the preset's sunrise (about 11.7 h local solar
        // time): the morning's warming outruns the prototype's pumps (docs/system.md).
        z_target: 1800.0,
        release_after: 7.0 * 3600.0,
        duration: 12600.0,
        step_size: 1.0,
    },
    Flight {
        name: "venus",
        preset: "presets/venus.toml",
        aerobot_fmu: "aerobot-venus.fmu",
        environment_fmu: "environment-venus.fmu",
        planet: "Venus",
        controller_fmu: crate::controller::FMU_FILE,
        deadband: 500.0,
        lead_time: 1200.0,
        z_target: 57000.0,
        release_after: 0.0,
        duration: 86400.0,
        step_size: 60.0,
    },
];

fn controller_component(fmu_dir: &Path, flight: &Flight, aerobot: &aerobot_physics::Params) -> Component {
    // The limits are the aerobot design's own (its preset), not retyped here.
    let limits = controller_physics::Params::for_aerobot(aerobot);
    Component {
        name: "controller",
        fmu: fmu_dir.join(flight.controller_fmu),
        bindings: vec![
            ("deadband", ParamValue::Real(flight.deadband)),
            ("lead_time", ParamValue::Real(flight.lead_time)),
            ("dP_SP_min", ParamValue::Real(limits.dp_sp_min)),
            ("dP_SP_max", ParamValue::Real(limits.dp_sp_max)),
            ("z_target", ParamValue::Real(flight.z_target)),
        ],
    }
}

/// The altitude-hold system of a flight with the aerobot's own environment (its built-in
/// atmosphere and the constant radiation inputs of its preset): aerobot + controller.
pub fn hold_system(root: &Path, fmu_dir: &Path, flight: &Flight) -> Result<System, String> {
    let preset = read_preset(root, flight)?;
    Ok(System {
        name: leak(format!("{}-hold", flight.name)),
        description: format!(
            "{}: the altitude-hold controller on the aerobot with its own environment",
            preset.name
        ),
        components: vec![
            Component {
                name: "aerobot",
                fmu: fmu_dir.join(flight.aerobot_fmu),
                bindings: release_binding(flight, &preset.values.params)?,
            },
            controller_component(fmu_dir, flight, &preset.values.params),
        ],
        connections: loop_connections(),
        inputs: Vec::new(),
        experiment: (0.0, flight.duration),
        step_size: flight.step_size,
    })
}

/// The closed loop of a flight: aerobot + environment + controller, every connection.
/// `coupled_aerobot` is the flight's aerobot FMU built to read its environment from its
/// inputs ([`coupled_preset`]): a binding of the Enumeration `environment` would be
/// dropped by libcosim and ecos, which would then fly another system.
pub fn closed_loop_system(
    root: &Path,
    fmu_dir: &Path,
    coupled_aerobot: &Path,
    flight: &Flight,
) -> Result<System, String> {
    let preset = read_preset(root, flight)?;
    let p = &preset.values.params;
    check_planet(&fmu_dir.join(flight.environment_fmu), flight)?;
    let release = release_binding(flight, p)?;
    let connections = closed_loop_connections();
    Ok(System {
        name: leak(format!("{}-closed-loop", flight.name)),
        description: format!(
            "{}: the aerobot in the environment FMU's radiation, winds and atmosphere, held by the altitude-hold controller",
            preset.name
        ),
        components: vec![
            Component {
                name: "aerobot",
                fmu: coupled_aerobot.to_path_buf(),
                bindings: release.clone(),
            },
            Component {
                name: "environment",
                fmu: fmu_dir.join(flight.environment_fmu),
                // The environment's temperature offset and ground are the aerobot design's
                // (its preset): one declaration. Its planet is the FMU's own (checked).
                bindings: [
                    vec![("T_offset", ParamValue::Real(p.site.t_offset)), ("z_ground", ParamValue::Real(p.site.z_ground))],
                    release,
                ]
                .concat(),
            },
            controller_component(fmu_dir, flight, p),
        ],
        connections,
        inputs: Vec::new(),
        experiment: (0.0, flight.duration),
        step_size: flight.step_size,
    })
}

/// The release instant as a `start_utc` binding (none for a release at the preset's own
/// time 0).
fn release_binding(
    flight: &Flight,
    p: &aerobot_physics::Params,
) -> Result<Vec<(&'static str, ParamValue)>, String> {
    if flight.release_after == 0.0 {
        return Ok(Vec::new());
    }
    if p.site.planet != aerobot_physics::Planet::Earth {
        return Err(format!("{}: a release after time 0 is a start_utc, which only Earth has", flight.name));
    }
    let start = environment_physics::time::parse_iso8601(&p.site.start_utc)
        .map_err(|e| format!("{}: start_utc {:?}: {e}", flight.preset, p.site.start_utc))?;
    let release = environment_physics::time::format_iso8601(start.plus_seconds(flight.release_after));
    Ok(vec![("start_utc", ParamValue::String(release))])
}

/// The flight's preset as the closed loop's aerobot: the sun, fluxes and winds from its
/// inputs and the atmosphere from its `*_in` inputs, as start values.
pub fn coupled_preset(root: &Path, flight: &Flight) -> Result<String, String> {
    let mut preset = read_preset(root, flight)?;
    preset.values.params.environment = aerobot_physics::EnvironmentSource::Inputs;
    preset.values.params.external_atmosphere = true;
    preset.name = format!("{}, coupled to an environment FMU", preset.name);
    preset.description = format!(
        "{} Built for the closed-loop system: environment = inputs and external_atmosphere = true \
         are its start values.",
        preset.description
    );
    preset.to_toml()
}

/// The environment FMU's `planet` start value must be the flight's planet (an Enumeration
/// is not bound in the system: [`ParamValue`]).
fn check_planet(env_fmu: &Path, flight: &Flight) -> Result<(), String> {
    let bytes = std::fs::read(env_fmu).map_err(|e| format!("{}: {e}", env_fmu.display()))?;
    let vars = fmu_variables(&bytes).map_err(|e| format!("{}: {e}", env_fmu.display()))?;
    let planet = find(&vars, "environment", "planet")?;
    let want = planet.items.iter().find(|(n, _)| n == flight.planet).map(|(_, v)| v.to_string());
    if want.is_none() || planet.start != want {
        return Err(format!(
            "{}: planet starts at {:?}, the {} flight needs {} ({want:?})",
            env_fmu.display(),
            planet.start,
            flight.name,
            flight.planet
        ));
    }
    Ok(())
}

fn read_preset(root: &Path, flight: &Flight) -> Result<aerobot_variables::Preset, String> {
    let path = root.join(flight.preset);
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    aerobot_variables::parse_preset(&text).map_err(|e| format!("{}: {e}", path.display()))
}

/// System names are few and live for the whole run.
pub(crate) fn leak(s: String) -> &'static str {
    Box::leak(s.into_boxed_str())
}

/// Packages a preset's text as an aerobot FMU: (preset text, its documents' folder, its
/// name in messages, the FMU to write).
pub type PackageAerobot<'a> = dyn Fn(&str, &Path, &str, &Path) -> Result<(), String> + 'a;

/// Writes `<target>/ssp/<flight>-hold.ssp` for every flight and, when its environment FMU
/// exists and the aerobot has the `environment` source parameter,
/// `<target>/ssp/<flight>-closed-loop.ssp` with its coupled aerobot FMU (packaged by
/// `package` into `<target>/ssp/fmu/`).
pub fn write_default_systems(root: &Path, target: &Path, package: &PackageAerobot) -> Result<(), String> {
    let (fmu_dir, ssp_dir) = (target.join("fmu"), target.join("ssp"));
    for flight in FLIGHTS {
        write_systems(root, &fmu_dir, &ssp_dir, &ssp_dir.join("fmu"), flight, package)?;
    }
    Ok(())
}

/// Writes the systems of one flight whose FMUs are in `fmu_dir`: `<ssp_dir>/<flight>-hold.ssp`
/// and, when its environment FMU exists and the aerobot has the `environment` source
/// parameter, `<ssp_dir>/<flight>-closed-loop.ssp` with its coupled aerobot FMU (packaged by
/// `package` into `coupled_dir`). Returns the systems' files.
pub fn write_systems(
    root: &Path,
    fmu_dir: &Path,
    ssp_dir: &Path,
    coupled_dir: &Path,
    flight: &Flight,
    package: &PackageAerobot,
) -> Result<Vec<PathBuf>, String> {
    let mut systems = vec![hold_system(root, fmu_dir, flight)?];
    let env = fmu_dir.join(flight.environment_fmu);
    if !env.is_file() {
        eprintln!("fmu-build: warning: no {}: {}-closed-loop.ssp is not written", env.display(), flight.name);
    } else if aerobot_variables::entry("environment").is_none() {
        eprintln!(
            "fmu-build: warning: the aerobot has no parameter `environment` (its source of radiation and \
             winds): {}-closed-loop.ssp is not written",
            flight.name
        );
    } else {
        let stem = flight.aerobot_fmu.trim_end_matches(".fmu");
        let coupled = coupled_dir.join(format!("{stem}-coupled.fmu"));
        let preset = root.join(flight.preset);
        let docs = preset.parent().unwrap_or(root);
        let source = format!("{} (coupled)", preset.display());
        package(&coupled_preset(root, flight)?, docs, &source, &coupled)?;
        systems.push(closed_loop_system(root, fmu_dir, &coupled, flight)?);
    }
    let mut written = Vec::new();
    for s in systems {
        let out = ssp_dir.join(format!("{}.ssp", s.name));
        let size = write_ssp(&s, &out)?;
        println!(
            "wrote {} ({size} bytes; {} components, {} connections)",
            out.display(),
            s.components.len(),
            s.connections.len()
        );
        written.push(out);
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::connections::connect;

    fn var(name: &str, causality: &str, ty: &str) -> FmuVariable {
        FmuVariable {
            name: name.into(),
            causality: causality.into(),
            var_type: ty.into(),
            items: Vec::new(),
            start: None,
        }
    }

    fn system(connections: Vec<Connection>, bindings: Vec<(&'static str, ParamValue)>) -> System {
        System {
            name: "s",
            description: "test".into(),
            components: vec![
                Component { name: "a", fmu: "x/a.fmu".into(), bindings },
                Component { name: "c", fmu: "x/c.fmu".into(), bindings: Vec::new() },
            ],
            connections,
            inputs: Vec::new(),
            experiment: (0.0, 10.0),
            step_size: 1.0,
        }
    }

    fn vars() -> BTreeMap<&'static str, Vec<FmuVariable>> {
        let mut e = var("environment", "parameter", "Enumeration");
        e.items = vec![("builtin".into(), 1), ("inputs".into(), 2)];
        BTreeMap::from([
            (
                "a",
                vec![
                    var("z", "output", "Real"),
                    var("vent_cmd", "input", "Real"),
                    var("k", "parameter", "Real"),
                    e,
                ],
            ),
            (
                "c",
                vec![
                    var("z", "input", "Real"),
                    var("vent_cmd", "output", "Real"),
                    var("mode", "output", "Integer"),
                ],
            ),
        ])
    }

    #[test]
    fn a_good_system_has_its_connections_and_bindings() {
        let s = system(
            vec![connect(("a", "z"), ("c", "z")), connect(("c", "vent_cmd"), ("a", "vent_cmd"))],
            vec![("k", ParamValue::Real(2.5))],
        );
        let x = ssd_xml(&s, &vars()).unwrap();
        roxmltree::Document::parse(&x).unwrap();
        assert!(x.contains(
            "<ssd:Connection startElement=\"a\" startConnector=\"z\" endElement=\"c\" endConnector=\"z\"/>"
        ));
        assert!(x.contains("<ssv:Parameter name=\"k\"><ssv:Real value=\"2.5\"/></ssv:Parameter>"));
        assert!(x.contains(&format!("<ssv:ParameterSet version=\"1.0\" name=\"{PARAMETER_SET}\">")));
        assert!(x.contains("source=\"resources/a.fmu\""));
        // The communication step, where libcosim reads it.
        let doc = roxmltree::Document::parse(&x).unwrap();
        let step = doc.descendants().find(|n| n.has_tag_name("FixedStepAlgorithm")).unwrap();
        assert_eq!(step.attribute("baseStepSize"), Some("1.0"));
        assert!(step.ancestors().any(|n| n.has_tag_name("DefaultExperiment")));
        // And where OMSimulator reads it, on the system.
        let oms = doc.descendants().find(|n| n.has_tag_name("FixedStepMaster")).unwrap();
        assert_eq!(oms.attribute("stepSize"), Some("1.0"));
        assert!(oms.ancestors().any(|n| n.has_tag_name("System")));
    }

    #[test]
    fn names_are_identifiers() {
        assert_eq!(identifier("nevada-closed-loop"), "nevada_closed_loop");
        let mut s = system(vec![], vec![]);
        s.name = "venus-hold";
        let x = ssd_xml(&s, &vars()).unwrap();
        let doc = roxmltree::Document::parse(&x).unwrap();
        for n in doc
            .descendants()
            .filter(|n| n.has_tag_name("System") || n.has_tag_name("SystemStructureDescription"))
        {
            assert_eq!(n.attribute("name"), Some("venus_hold"));
        }
    }

    #[test]
    fn mistakes_are_named() {
        let e = ssd_xml(&system(vec![connect(("c", "z"), ("a", "z"))], vec![]), &vars()).unwrap_err();
        assert!(e.contains("a.z is a output, not an input"), "{e}");
        let e =
            ssd_xml(&system(vec![connect(("c", "mode"), ("a", "vent_cmd"))], vec![]), &vars()).unwrap_err();
        assert!(e.contains("the types differ"), "{e}");
        let e = ssd_xml(&system(vec![connect(("a", "zz"), ("c", "z"))], vec![]), &vars()).unwrap_err();
        assert!(e.contains("no variable \"zz\""), "{e}");
        // An Enumeration is refused: libcosim and ecos would drop the binding.
        let e = ssd_xml(&system(vec![], vec![("environment", ParamValue::Integer(2))]), &vars()).unwrap_err();
        assert!(e.contains("a.environment is an Enumeration") && e.contains("start value"), "{e}");
        let e = ssd_xml(&system(vec![], vec![("k", ParamValue::Boolean(true))]), &vars()).unwrap_err();
        assert!(e.contains("cannot be bound"), "{e}");
    }
}
