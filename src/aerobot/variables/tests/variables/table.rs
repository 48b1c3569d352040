//! The aerobot variable table against the model's structs, docs/requirements.md section 4, the FMI 2.0
//! rules and the XML it generates. Run with `cargo test -p aerobot-variables`.

use std::collections::{BTreeMap, BTreeSet};

use aerobot_physics::{Inputs, ModelValues, Params};
use aerobot_variables::{self as aerobot, table};
use model_description::{check_table, xml, Access, Causality, Value, VarType, VrIndex};
use serde_json::Value as Json;

/// All leaves of a JSON value as "path" -> value.
fn leaves(prefix: &str, v: &Json, out: &mut BTreeMap<String, Json>) {
    match v {
        Json::Object(map) => {
            for (k, x) in map {
                leaves(&format!("{prefix}.{k}"), x, out);
            }
        }
        _ => {
            out.insert(prefix.to_string(), v.clone());
        }
    }
}

fn flat(values: &ModelValues) -> BTreeMap<String, Json> {
    let mut out = BTreeMap::new();
    leaves("", &serde_json::to_value(values).unwrap(), &mut out);
    out
}

/// A value different from `x` inside the entry's range.
fn other_real(e: &model_description::Entry<ModelValues>, x: f64) -> f64 {
    let candidate = match (e.min, e.max) {
        (Some(lo), Some(hi)) => lo + 0.37 * (hi - lo),
        (Some(lo), None) => lo.max(x) * 1.5 + 0.125,
        (None, Some(hi)) => hi.min(x) - 0.125,
        (None, None) => x * 1.5 + 0.125,
    };
    assert_ne!(candidate, x, "{}", e.name);
    candidate
}

#[test]
fn feedthrough_resolves() {
    aerobot::FEEDTHROUGH.check(&aerobot::variables(&ModelValues::default())).unwrap();
}

#[test]
fn table_is_consistent_with_fmi_rules() {
    check_table(table()).unwrap();
    VrIndex::new(table()).unwrap();
}

#[test]
fn value_references_and_names_are_unique() {
    let mut vrs = BTreeSet::new();
    let mut names = BTreeSet::new();
    for e in table() {
        assert!(vrs.insert(e.value_reference), "duplicate vr {}", e.value_reference);
        assert!(names.insert(e.name), "duplicate name {}", e.name);
    }
    let index = VrIndex::new(table()).unwrap();
    for (row, e) in table().iter().enumerate() {
        assert_eq!(index.get(e.value_reference), Some(row));
    }
    assert_eq!(index.get(99_999), None);
    assert_eq!(index.get(0), None);
}

/// Setting each settable variable changes exactly one field of Params/Inputs, and every
/// field of Params and Inputs is reached by exactly one variable.
#[test]
fn every_parameter_and_input_field_is_reachable_exactly_once() {
    let base = ModelValues::default();
    let base_flat = flat(&base);
    let mut reached: BTreeMap<String, &str> = BTreeMap::new();
    for e in table().iter().filter(|e| e.settable()) {
        let mut v = base.clone();
        let new = match e.get(&base) {
            Value::Real(x) => Value::Real(other_real(e, x)),
            Value::Boolean(b) => Value::Boolean(!b),
            Value::Integer(i) => Value::Integer(if i == 1 { 2 } else { 1 }),
            Value::String(x) => Value::String(format!("{x}, changed")),
        };
        e.set(&mut v, &new).unwrap();
        assert_eq!(e.get(&v), new, "{} reads back what was set", e.name);
        let changed: Vec<String> =
            flat(&v).into_iter().filter(|(k, x)| base_flat[k] != *x).map(|(k, _)| k).collect();
        assert_eq!(changed.len(), 1, "{} changed {changed:?}", e.name);
        assert_eq!(format!(".{}", e.path), changed[0], "{}: path", e.name);
        if let Some(prev) = reached.insert(changed[0].clone(), e.name) {
            panic!("{} and {prev} both write {}", e.name, changed[0]);
        }
    }
    let expected: BTreeSet<String> = base_flat
        .keys()
        .filter(|k| k.starts_with(".params.") || k.starts_with(".inputs."))
        .cloned()
        .collect();
    let got: BTreeSet<String> = reached.keys().cloned().collect();
    assert_eq!(
        got,
        expected,
        "fields without a variable: {:?}",
        expected.difference(&got).collect::<Vec<_>>()
    );
}

/// Every output field is read by exactly one output variable (set the field through
/// serde, read it through the table).
#[test]
fn every_output_field_is_readable_exactly_once() {
    let base = ModelValues::default();
    let keys: Vec<String> = flat(&base).into_keys().filter(|k| k.starts_with(".outputs.")).collect();
    let outputs: Vec<_> = table().iter().filter(|e| e.causality == Causality::Output).collect();
    assert_eq!(outputs.len(), keys.len());
    for key in &keys {
        let field = key.trim_start_matches(".outputs.");
        let mut json = serde_json::to_value(&base).unwrap();
        let slot = &mut json["outputs"][field];
        // (the one enumeration output, shape_regime, defaults to slack)
        let marked = match slot {
            Json::Bool(_) => Value::Boolean(true),
            Json::String(_) => Value::Integer(aerobot_physics::ShapeRegime::Necked as i32),
            _ => Value::Real(1234.5),
        };
        *slot = match &marked {
            Value::Boolean(b) => Json::Bool(*b),
            Value::Real(x) => serde_json::json!(*x),
            Value::Integer(_) => Json::String("necked".into()),
            _ => unreachable!(),
        };
        let v: ModelValues = serde_json::from_value(json).unwrap();
        let readers: Vec<&str> =
            outputs.iter().filter(|e| e.get(&v) != e.get(&base)).map(|e| e.name).collect();
        assert_eq!(readers.len(), 1, "outputs.{field} is read by {readers:?}");
        assert_eq!(aerobot::entry(readers[0]).unwrap().path, format!("outputs.{field}"));
        assert_eq!(outputs.iter().find(|e| e.name == readers[0]).unwrap().get(&v), marked);
    }
}

#[test]
fn outputs_and_enums_cannot_be_set_wrongly() {
    let mut v = ModelValues::default();
    let z = aerobot::entry("z").unwrap();
    let err = z.set(&mut v, &Value::Real(5.0)).unwrap_err();
    assert!(err.contains("z") && err.contains("cannot be set"), "{err}");
    let planet = aerobot::entry("planet").unwrap();
    let err = planet.set(&mut v, &Value::Integer(3)).unwrap_err();
    assert!(err.contains("planet = 3"), "{err}");
    planet.set(&mut v, &Value::Integer(2)).unwrap();
    assert_eq!(v.params.site.planet, aerobot_physics::Planet::Venus);
    let pump = aerobot::entry("pump_cmd").unwrap();
    let err = pump.set(&mut v, &Value::Real(1.5)).unwrap_err();
    assert!(err.contains("pump_cmd = 1.5") && err.contains("maximum"), "{err}");
    let err = pump.set(&mut v, &Value::Real(f64::NAN)).unwrap_err();
    assert!(err.contains("pump_cmd = NaN"), "{err}");
    assert_eq!(v.inputs.pump_cmd, 0.0, "a rejected value leaves the struct unchanged");
    let err = pump.set(&mut v, &Value::Boolean(true)).unwrap_err();
    assert!(err.contains("pump_cmd"), "{err}");
}

/// docs/requirements.md section 4, the contract: these names with these units and causalities.
#[test]
fn spec_contract_variables_exist() {
    let spec: &[(&str, Option<&str>, Causality)] = &[
        ("pump_cmd", Some("1"), Causality::Input),
        ("vent_cmd", Some("1"), Causality::Input),
        ("E_solar_direct", Some("W/m2"), Causality::Input),
        ("E_solar_up", Some("W/m2"), Causality::Input),
        ("E_ir_up", Some("W/m2"), Causality::Input),
        ("E_ir_down", Some("W/m2"), Causality::Input),
        ("sun_zenith", Some("rad"), Causality::Input),
        ("wind_east", Some("m/s"), Causality::Input),
        ("wind_north", Some("m/s"), Causality::Input),
        ("wind_up", Some("m/s"), Causality::Input),
        ("P_atm_in", Some("Pa"), Causality::Input),
        ("T_atm_in", Some("K"), Causality::Input),
        ("planet", None, Causality::Parameter),
        ("external_atmosphere", None, Causality::Parameter),
        ("T_offset", Some("K"), Causality::Parameter),
        ("z_ground", Some("m"), Causality::Parameter),
        ("R_SP", Some("m"), Causality::Parameter),
        ("R_ZP_top", Some("m"), Causality::Parameter),
        ("R_ZP_bottom", Some("m"), Causality::Parameter),
        ("cone_half_angle", Some("rad"), Causality::Parameter),
        ("m_payload", Some("kg"), Causality::Parameter),
        ("areal_density_ZP", Some("kg/m2"), Causality::Parameter),
        ("areal_density_SP", Some("kg/m2"), Causality::Parameter),
        ("m_fittings", Some("kg"), Causality::Parameter),
        ("alpha_ZP", Some("1"), Causality::Parameter),
        ("eps_ZP", Some("1"), Causality::Parameter),
        ("eps_SP", Some("1"), Causality::Parameter),
        ("gas_ir_emissivity", Some("1"), Causality::Parameter),
        ("convection_scale", Some("1"), Causality::Parameter),
        ("external_convection", None, Causality::Parameter),
        ("Cd_top", Some("1"), Causality::Parameter),
        ("Cd_side", Some("1"), Causality::Parameter),
        ("Cm", Some("1"), Causality::Parameter),
        ("V_dot_pump", Some("m3/s"), Causality::Parameter),
        ("d_vent", Some("m"), Causality::Parameter),
        ("Cd_vent", Some("1"), Causality::Parameter),
        ("dP_SP_max", Some("Pa"), Causality::Parameter),
        ("z0", Some("m"), Causality::Parameter),
        ("free_lift0", Some("kg"), Causality::Parameter),
        ("dP_SP0", Some("Pa"), Causality::Parameter),
        ("lat0", Some("deg"), Causality::Parameter),
        ("lon0", Some("deg"), Causality::Parameter),
        ("z", Some("m"), Causality::Output),
        ("v_z", Some("m/s"), Causality::Output),
        ("lat", Some("deg"), Causality::Output),
        ("lon", Some("deg"), Causality::Output),
        ("v_east", Some("m/s"), Causality::Output),
        ("v_north", Some("m/s"), Causality::Output),
        ("T1", Some("K"), Causality::Output),
        ("T2", Some("K"), Causality::Output),
        ("T3", Some("K"), Causality::Output),
        ("T4", Some("K"), Causality::Output),
        ("T_ZP", Some("K"), Causality::Output),
        ("T_SP", Some("K"), Causality::Output),
        ("m_ZP", Some("kg"), Causality::Output),
        ("m_SP", Some("kg"), Causality::Output),
        ("P_SP", Some("Pa"), Causality::Output),
        ("dP_SP", Some("Pa"), Causality::Output),
        ("V_ZP", Some("m3"), Causality::Output),
        ("V_total", Some("m3"), Causality::Output),
        ("P_atm", Some("Pa"), Causality::Output),
        ("T_atm", Some("K"), Causality::Output),
        ("rho_atm", Some("kg/m3"), Causality::Output),
        ("free_lift", Some("kg"), Causality::Output),
        ("F_buoyancy", Some("N"), Causality::Output),
        ("F_drag_z", Some("N"), Causality::Output),
        ("mdot_pump", Some("kg/s"), Causality::Output),
        ("mdot_vent", Some("kg/s"), Causality::Output),
        ("pump_power", Some("W"), Causality::Output),
        ("pump_energy", Some("J"), Causality::Output),
        ("A_top", Some("m2"), Causality::Output),
        ("A_side", Some("m2"), Causality::Output),
    ];
    for (name, unit, causality) in spec {
        let e = aerobot::entry(name).unwrap_or_else(|| panic!("{name} missing"));
        assert_eq!(e.unit, *unit, "{name}");
        assert_eq!(e.causality, *causality, "{name}");
        assert!(!e.description.is_empty(), "{name}");
    }
    assert_eq!(aerobot::entry("planet").unwrap().var_type(), VarType::Enumeration("Planet"));
    assert_eq!(aerobot::entry("external_atmosphere").unwrap().var_type(), VarType::Boolean);
    for flag in ["zp_full", "sp_slack", "sp_overpressure", "on_ground"] {
        let e = aerobot::entry(flag).unwrap();
        assert_eq!((e.var_type(), e.causality), (VarType::Boolean, Causality::Output));
    }
}

/// docs/requirements.md section 4 defaults, read through the table from the model's defaults.
#[test]
fn spec_defaults_through_the_table() {
    let v = ModelValues::default();
    let real = |name: &str| match aerobot::entry(name).unwrap().get(&v) {
        Value::Real(x) => x,
        other => panic!("{name}: {other:?}"),
    };
    for (name, x) in [
        ("T_offset", 20.0),
        ("R_SP", 1.25),
        ("R_ZP_top", 2.5),
        ("R_ZP_bottom", 1.25),
        ("m_payload", 26.5),
        ("alpha_ZP", 0.08),
        ("eps_ZP", 0.52),
        ("gas_ir_emissivity", 0.0),
        ("convection_scale", 1.0),
        ("Cd_top", 0.8),
        ("Cd_side", 1.0),
        ("Cm", 0.2),
        ("d_vent", 0.007),
        ("dP_SP_max", 14000.0),
        ("z0", 1300.0),
        ("free_lift0", 0.42),
    ] {
        assert_eq!(real(name), x, "{name}");
    }
    assert!((real("cone_half_angle") - 30f64.to_radians()).abs() < 1e-15);
    assert_eq!(aerobot::entry("planet").unwrap().get(&v), Value::Integer(1));
    // max(forced, natural) is the default (docs/model.md, "External convection": a float
    // balloon barely moves through the air).
    assert_eq!(aerobot::entry("external_convection").unwrap().get(&v), Value::Integer(2));
    assert_eq!(aerobot::entry("environment").unwrap().get(&v), Value::Integer(1));
    assert_eq!(aerobot::entry("thermal_init").unwrap().get(&v), Value::Integer(1));
}

fn parse(xml_text: &str) -> roxmltree::Document<'_> {
    roxmltree::Document::parse(xml_text).expect("well-formed XML")
}

#[test]
fn xml_structure_is_fmi2_cosimulation() {
    let values = ModelValues::default();
    let md = aerobot::description(&values);
    let text = xml::to_xml(&md);
    let doc = parse(&text);
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "fmiModelDescription");
    assert_eq!(root.attribute("fmiVersion"), Some("2.0"));
    assert_eq!(root.attribute("modelName"), Some("aerobot"));
    assert_eq!(root.attribute("guid"), Some(md.guid.as_str()));
    assert_eq!(root.attribute("generationTool"), Some(aerobot::GENERATION_TOOL));
    assert_eq!(root.attribute("variableNamingConvention"), Some("flat"));

    let child =
        |name: &str| root.children().find(|n| n.has_tag_name(name)).unwrap_or_else(|| panic!("no {name}"));
    let cs = child("CoSimulation");
    for (attr, value) in [
        ("modelIdentifier", "aerobot"),
        ("canHandleVariableCommunicationStepSize", "true"),
        ("canGetAndSetFMUstate", "true"),
        ("canSerializeFMUstate", "true"),
        ("canNotUseMemoryManagementFunctions", "true"),
        ("needsExecutionTool", "false"),
        ("canInterpolateInputs", "false"),
        ("maxOutputDerivativeOrder", "0"),
        ("canRunAsynchronuously", "false"),
        ("providesDirectionalDerivative", "false"),
    ] {
        assert_eq!(cs.attribute(attr), Some(value), "{attr}");
    }

    // Element order of the FMI 2.0 schema.
    let order: Vec<&str> = root.children().filter(|n| n.is_element()).map(|n| n.tag_name().name()).collect();
    assert_eq!(
        order,
        [
            "CoSimulation",
            "UnitDefinitions",
            "TypeDefinitions",
            "LogCategories",
            "DefaultExperiment",
            "ModelVariables",
            "ModelStructure"
        ]
    );

    let de = child("DefaultExperiment");
    assert_eq!(de.attribute("startTime"), Some("0.0"));
    assert_eq!(de.attribute("stopTime"), Some("7200.0"));
    assert_eq!(de.attribute("tolerance").unwrap().parse::<f64>().unwrap(), values.params.rtol);

    let cats: Vec<&str> = child("LogCategories").children().filter_map(|n| n.attribute("name")).collect();
    for c in
        ["logEvents", "logStatusWarning", "logStatusError", "logStatusDiscard", "logStatusFatal", "logAll"]
    {
        assert!(cats.contains(&c), "{c}");
    }

    // Units: every unit and display unit used is defined, each once, with a BaseUnit.
    let mut units: BTreeMap<&str, BTreeSet<&str>> = BTreeMap::new();
    for u in child("UnitDefinitions").children().filter(|n| n.has_tag_name("Unit")) {
        assert!(u.children().any(|n| n.has_tag_name("BaseUnit")));
        let du = u
            .children()
            .filter(|n| n.has_tag_name("DisplayUnit"))
            .filter_map(|n| n.attribute("name"))
            .collect();
        assert!(units.insert(u.attribute("name").unwrap(), du).is_none());
    }
    let types: BTreeSet<&str> =
        child("TypeDefinitions").children().filter_map(|n| n.attribute("name")).collect();
    assert_eq!(
        types,
        BTreeSet::from(["Planet", "ExternalConvection", "Environment", "ThermalInit", "ShapeRegime"])
    );

    let vars: Vec<_> =
        child("ModelVariables").children().filter(|n| n.has_tag_name("ScalarVariable")).collect();
    assert_eq!(vars.len(), table().len());
    let mut output_indices = Vec::new();
    for (i, (sv, e)) in vars.iter().zip(table()).enumerate() {
        assert_eq!(sv.attribute("name"), Some(e.name));
        assert_eq!(sv.attribute("valueReference").unwrap().parse::<u32>().unwrap(), e.value_reference);
        assert_eq!(sv.attribute("causality"), Some(e.causality.as_str()));
        assert_eq!(sv.attribute("variability"), Some(e.variability.as_str()));
        let ty = sv.children().find(|n| n.is_element()).unwrap();
        if let Some(u) = ty.attribute("unit") {
            let du = units.get(u).unwrap_or_else(|| panic!("{}: unit {u} undefined", e.name));
            if let Some(d) = ty.attribute("displayUnit") {
                assert!(du.contains(d), "{}: display unit {d}", e.name);
            }
        }
        if let Some(t) = ty.attribute("declaredType") {
            assert!(types.contains(t));
        }
        match e.causality {
            Causality::Input => {
                assert!(sv.attribute("initial").is_none());
                assert!(ty.attribute("start").is_some(), "{}", e.name);
            }
            Causality::Parameter => assert!(ty.attribute("start").is_some(), "{}", e.name),
            Causality::Output => {
                assert!(ty.attribute("start").is_none(), "{}", e.name);
                output_indices.push(i + 1);
            }
            _ => {}
        }
        // Start values equal the defaults bit for bit.
        if let Some(start) = ty.attribute("start") {
            match e.get(&values) {
                Value::Real(x) => {
                    assert_eq!(start.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{}", e.name)
                }
                Value::Integer(k) => assert_eq!(start.parse::<i32>().unwrap(), k),
                Value::Boolean(b) => assert_eq!(start, b.to_string()),
                Value::String(x) => assert_eq!(start, x),
            }
        }
        match e.access {
            Access::Real { .. } => assert_eq!(ty.tag_name().name(), "Real"),
            Access::Boolean { .. } => assert_eq!(ty.tag_name().name(), "Boolean"),
            Access::Enumeration { .. } => assert_eq!(ty.tag_name().name(), "Enumeration"),
            Access::Integer { .. } => assert_eq!(ty.tag_name().name(), "Integer"),
            Access::String { .. } => assert_eq!(ty.tag_name().name(), "String"),
        }
    }

    let ms = child("ModelStructure");
    let indices = |tag: &str| -> Vec<usize> {
        ms.children()
            .find(|n| n.has_tag_name(tag))
            .unwrap()
            .children()
            .filter_map(|n| n.attribute("index"))
            .map(|s| s.parse().unwrap())
            .collect()
    };
    assert_eq!(indices("Outputs"), output_indices);
    assert_eq!(indices("InitialUnknowns"), output_indices);
    // No output is fed through from an input (aerobot_variables::FEEDTHROUGH): every
    // output says so, with an empty list.
    let outputs = ms.children().find(|n| n.has_tag_name("Outputs")).unwrap();
    for u in outputs.children().filter(|n| n.has_tag_name("Unknown")) {
        assert_eq!(u.attribute("dependencies"), Some(""), "index {:?}", u.attribute("index"));
        assert_eq!(u.attribute("dependenciesKind"), None);
    }
    assert_eq!(output_indices.len(), 46);
}

#[test]
fn guid_is_deterministic_and_covers_start_values() {
    let v = ModelValues::default();
    let g = aerobot::guid(&v);
    assert_eq!(g, aerobot::guid(&v.clone()));
    assert_eq!(g.len(), 38);
    let parts: Vec<&str> = g.trim_matches(|c| c == '{' || c == '}').split('-').collect();
    assert_eq!(parts.iter().map(|p| p.len()).collect::<Vec<_>>(), [8, 4, 4, 4, 12]);
    assert!(parts.iter().all(|p| p.chars().all(|c| c.is_ascii_hexdigit())));
    let mut w = v.clone();
    w.params.m_payload += 1e-9;
    assert_ne!(aerobot::guid(&w), g, "a start value enters the GUID");
    // Outputs have no start values: they do not change the interface.
    let mut o = v.clone();
    o.outputs.z = 42.0;
    assert_eq!(aerobot::guid(&o), g);
}

#[test]
fn xml_escapes_text() {
    assert_eq!(xml::escape("a<b & \"c\" 'd' >\n"), "a&lt;b &amp; &quot;c&quot; &apos;d&apos; &gt;&#10;");
    let mut md = aerobot::description(&ModelValues::default());
    md.description = "5 < 6 & \"quoted\"".into();
    let text = xml::to_xml(&md);
    assert_eq!(parse(&text).root_element().attribute("description"), Some("5 < 6 & \"quoted\""));
}

#[test]
fn nevada_preset_is_exactly_the_defaults() {
    let p = testkit::preset("nevada", aerobot::parse_preset);
    assert_eq!(p.values.params, Params::nevada());
    assert_eq!(p.values.inputs, Inputs::default());
    assert_eq!(p.name, "Nevada prototype");
    assert_eq!(aerobot::guid(&p.values), aerobot::guid(&ModelValues::default()));
    let md = aerobot::preset_description(&p);
    assert_eq!(md.default_experiment.stop_time, 7200.0);
    assert!(md.description.contains("Nevada prototype"));
}

#[test]
fn venus_preset_loads() {
    let p = testkit::preset("venus", aerobot::parse_preset);
    assert_eq!(p.values.params.site.planet, aerobot_physics::Planet::Venus);
    assert_eq!(2.0 * p.values.params.r_zp_top, 12.5);
    assert_eq!(p.values.params.r_zp_bottom, p.values.params.r_sp);
    assert_eq!(p.values.params.m_payload, 100.0);
    assert_eq!(p.values.params.lat0, 5.0);
    assert_ne!(aerobot::guid(&p.values), aerobot::guid(&ModelValues::default()));
}

#[test]
fn preset_round_trip() {
    let mut v = ModelValues::default();
    v.params.site.planet = aerobot_physics::Planet::Venus;
    v.params.external_convection = aerobot_physics::ExternalConvection::Max;
    v.params.cone_half_angle = 0.1 + 0.2; // not a short decimal
    v.params.rtol = 1e-9;
    v.inputs.sun_zenith = std::f64::consts::FRAC_PI_3;
    let preset = aerobot::Preset {
        name: "test \"point\"".into(),
        description: "line 1\nline 2".into(),
        default_experiment: Some(aerobot::ExperimentOverride { stop_time: Some(3600.0), step_size: None }),
        documentation: vec!["../docs/sizing.md".into()],
        values: v.clone(),
    };
    let text = preset.to_toml().unwrap();
    let p = aerobot::parse_preset(&text).unwrap();
    assert_eq!(p, preset, "{text}");
    // The shipped presets round-trip too.
    for name in ["nevada", "venus"] {
        let original = testkit::preset(name, aerobot::parse_preset);
        assert_eq!(aerobot::parse_preset(&original.to_toml().unwrap()).unwrap(), original, "{name}");
    }
    assert!(text.contains("planet = \"venus\""), "{text}");
    assert!(text.contains("external_convection = \"max\""), "{text}");
}

#[test]
fn preset_errors_name_the_key_or_variable() {
    // (preset, what its error must name)
    for (text, named) in [
        ("[params]\nr_spp = 1.0\n", &["r_spp"][..]),
        ("[inputs]\nwind = 1.0\n", &["wind"]),
        ("[paramz]\n", &["paramz"]),
        ("[params]\nplanet = \"mars\"\n", &["mars"]),
        ("[params]\nm_payload = -1.0\n", &["m_payload = -1.0"]),
        ("[params]\nr_sp = nan\n", &["R_SP = NaN", "params.r_sp"]),
        ("[preset.default_experiment]\nstop_time = -5.0\n", &["stop_time"]),
        ("[params]\nr_sp = \"big\"\n", &["r_sp", "big"]),
    ] {
        let err = aerobot::load_preset(text).unwrap_err();
        assert!(named.iter().all(|n| err.contains(n)), "{text:?}: {err}");
    }
    // An empty preset is the defaults.
    assert_eq!(aerobot::load_preset("").unwrap(), ModelValues::default());
}
