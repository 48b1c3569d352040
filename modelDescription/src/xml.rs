//! `modelDescription.xml` writer (FMI 2.0, Co-Simulation).
//!
//! Written by hand rather than through a serializer so that the output is fully
//! determined by the [`ModelDescription`] (attribute order, number format): the GUID is a
//! hash of this text, and the packaged FMU must be byte-reproducible.
//!
//! Real numbers are written with Rust's shortest round-trip representation (`{:?}`), so a
//! start value in the XML parses back to exactly the binary's default, bit for bit.

use std::fmt::Write;

use crate::{
    has_start, Causality, DefaultExperiment, EnumerationType, ModelDescription, Unit, Value, VarType,
    Variable,
};

/// Escapes text for an XML attribute value (double-quoted) or element content.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            // Keep line structure of multi-line descriptions through attribute
            // normalisation (a raw newline in an attribute is read back as a space).
            '\n' => out.push_str("&#10;"),
            '\r' => out.push_str("&#13;"),
            '\t' => out.push_str("&#9;"),
            // Other control characters are not allowed in XML 1.0 at all.
            c if (c as u32) < 0x20 => {}
            c => out.push(c),
        }
    }
    out
}

/// An `xs:double` with shortest round-trip precision ("1e-6", "0.5235987755982988").
pub fn real(x: f64) -> String {
    if x.is_nan() {
        "NaN".into()
    } else if x.is_infinite() {
        if x > 0.0 {
            "INF".into()
        } else {
            "-INF".into()
        }
    } else {
        format!("{x:?}")
    }
}

fn value_text(v: &Value) -> String {
    match v {
        Value::Real(x) => real(*x),
        Value::Integer(i) => i.to_string(),
        Value::Boolean(b) => b.to_string(),
        Value::String(s) => escape(s),
    }
}

/// `ModelStructure` (FMI 2.0 section 2.2.8), by 1-based index (order of `ModelVariables`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ModelStructure {
    /// Every output, ascending, with its `dependencies` (the indices of the inputs it
    /// depends on directly, [`crate::Feedthrough`]); `None` omits the attribute.
    pub outputs: Vec<(usize, Option<Vec<usize>>)>,
    /// The initial unknowns: outputs whose initial is approx or calculated, and calculated
    /// parameters, ascending. Written without `dependencies` (they depend on the
    /// parameters and inputs set in initialization mode).
    pub initial_unknowns: Vec<usize>,
}

/// The model structure of `md`.
pub fn model_structure(md: &ModelDescription) -> ModelStructure {
    let mut outputs = Vec::new();
    let mut initial_unknowns = Vec::new();
    for (i, v) in md.variables.iter().enumerate() {
        let index = i + 1;
        match v.causality {
            Causality::Output => {
                outputs.push((index, md.feedthrough.dependencies(&md.variables, v.name)));
                if !has_start(v.causality, v.variability, v.initial)
                    || v.initial == Some(crate::Initial::Approx)
                {
                    initial_unknowns.push(index);
                }
            }
            Causality::CalculatedParameter => initial_unknowns.push(index),
            _ => {}
        }
    }
    ModelStructure { outputs, initial_unknowns }
}

/// Checks what the XML cannot say: the feedthrough declaration resolves against the
/// variables (every output has its `dependencies`), see [`crate::Feedthrough::check`].
pub fn check(md: &ModelDescription) -> Result<(), String> {
    md.feedthrough.check(&md.variables).map_err(|e| format!("{}: {e}", md.model_name))
}

/// An optional list element at `indent`: `<tag>`, each item written by `item`, `</tag>`;
/// nothing when there are no items.
fn section<T>(out: &mut String, indent: &str, tag: &str, items: &[T], mut item: impl FnMut(&mut String, &T)) {
    if items.is_empty() {
        return;
    }
    let _ = writeln!(out, "{indent}<{tag}>");
    for x in items {
        item(out, x);
    }
    let _ = writeln!(out, "{indent}</{tag}>");
}

/// The `factor` and `offset` attributes of a unit, each left out at its default.
fn write_scale(out: &mut String, factor: f64, offset: f64) {
    if factor != 1.0 {
        let _ = write!(out, " factor=\"{}\"", real(factor));
    }
    if offset != 0.0 {
        let _ = write!(out, " offset=\"{}\"", real(offset));
    }
}

fn write_unit(out: &mut String, u: &Unit) {
    let _ = write!(out, "    <Unit name=\"{}\">\n      <BaseUnit", escape(u.name));
    let b = &u.base;
    for (name, e) in [
        ("kg", b.kg),
        ("m", b.m),
        ("s", b.s),
        ("A", b.a),
        ("K", b.k),
        ("mol", b.mol),
        ("cd", b.cd),
        ("rad", b.rad),
    ] {
        if e != 0 {
            let _ = write!(out, " {name}=\"{e}\"");
        }
    }
    write_scale(out, b.factor, b.offset);
    out.push_str("/>\n");
    for d in &u.display_units {
        let _ = write!(out, "      <DisplayUnit name=\"{}\"", escape(d.name));
        write_scale(out, d.factor, d.offset);
        out.push_str("/>\n");
    }
    out.push_str("    </Unit>\n");
}

fn write_type(out: &mut String, t: &EnumerationType) {
    let _ = writeln!(out, "    <SimpleType name=\"{}\">\n      <Enumeration>", escape(t.name));
    for item in &t.items {
        let _ = write!(out, "        <Item name=\"{}\" value=\"{}\"", escape(item.name), item.value);
        if !item.description.is_empty() {
            let _ = write!(out, " description=\"{}\"", escape(item.description));
        }
        out.push_str("/>\n");
    }
    out.push_str("      </Enumeration>\n    </SimpleType>\n");
}

fn write_experiment(out: &mut String, e: &DefaultExperiment) {
    let _ = writeln!(
        out,
        "  <DefaultExperiment startTime=\"{}\" stopTime=\"{}\" tolerance=\"{}\" stepSize=\"{}\"/>",
        real(e.start_time),
        real(e.stop_time),
        real(e.tolerance),
        real(e.step_size)
    );
}

fn write_variable(out: &mut String, index: usize, v: &Variable) {
    let _ = write!(
        out,
        "    <!-- {index} -->\n    <ScalarVariable name=\"{}\" valueReference=\"{}\"",
        escape(v.name),
        v.value_reference
    );
    if !v.description.is_empty() {
        let _ = write!(out, " description=\"{}\"", escape(v.description));
    }
    let _ = write!(out, " causality=\"{}\" variability=\"{}\"", v.causality.as_str(), v.variability.as_str());
    if let Some(init) = v.initial {
        let _ = write!(out, " initial=\"{}\"", init.as_str());
    }
    out.push_str(">\n      ");
    let (element, declared) = match v.var_type {
        VarType::Real => ("Real", None),
        VarType::Integer => ("Integer", None),
        VarType::Boolean => ("Boolean", None),
        VarType::String => ("String", None),
        VarType::Enumeration(t) => ("Enumeration", Some(t)),
    };
    let _ = write!(out, "<{element}");
    if let Some(t) = declared {
        let _ = write!(out, " declaredType=\"{}\"", escape(t));
    }
    if let Some(u) = v.unit {
        let _ = write!(out, " unit=\"{}\"", escape(u));
    }
    if let Some(d) = v.display_unit {
        let _ = write!(out, " displayUnit=\"{}\"", escape(d));
    }
    // min/max are Real attributes on Real and (as integers) on Integer/Enumeration.
    let bound = |x: f64| match v.var_type {
        VarType::Real => real(x),
        _ => format!("{}", x as i64),
    };
    if matches!(v.var_type, VarType::Real | VarType::Integer | VarType::Enumeration(_)) {
        if let Some(min) = v.min {
            let _ = write!(out, " min=\"{}\"", bound(min));
        }
        if let Some(max) = v.max {
            let _ = write!(out, " max=\"{}\"", bound(max));
        }
    }
    if let Some(start) = &v.start {
        let _ = write!(out, " start=\"{}\"", value_text(start));
    }
    out.push_str("/>\n    </ScalarVariable>\n");
}

/// The complete `modelDescription.xml` of a Co-Simulation FMU.
pub fn to_xml(md: &ModelDescription) -> String {
    let mut out = String::with_capacity(64 * 1024);
    out.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        out,
        "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"{}\" guid=\"{}\" description=\"{}\" \
         author=\"{}\" version=\"{}\" generationTool=\"{}\" variableNamingConvention=\"flat\" \
         numberOfEventIndicators=\"0\">",
        escape(md.model_name),
        escape(&md.guid),
        escape(&md.description),
        escape(md.author),
        escape(md.version),
        escape(md.generation_tool)
    );
    let _ = writeln!(
        out,
        "  <CoSimulation modelIdentifier=\"{}\" needsExecutionTool=\"false\" \
         canHandleVariableCommunicationStepSize=\"true\" canInterpolateInputs=\"false\" \
         maxOutputDerivativeOrder=\"0\" canRunAsynchronuously=\"false\" \
         canBeInstantiatedOnlyOncePerProcess=\"false\" canNotUseMemoryManagementFunctions=\"true\" \
         canGetAndSetFMUstate=\"true\" canSerializeFMUstate=\"true\" \
         providesDirectionalDerivative=\"false\"/>",
        escape(md.model_identifier)
    );
    section(&mut out, "  ", "UnitDefinitions", &md.units, write_unit);
    section(&mut out, "  ", "TypeDefinitions", &md.enumerations, write_type);
    section(&mut out, "  ", "LogCategories", &md.log_categories, |out, c| {
        let _ = writeln!(
            out,
            "    <Category name=\"{}\" description=\"{}\"/>",
            escape(c.name),
            escape(c.description)
        );
    });
    write_experiment(&mut out, &md.default_experiment);
    out.push_str("  <ModelVariables>\n");
    for (i, v) in md.variables.iter().enumerate() {
        write_variable(&mut out, i + 1, v);
    }
    out.push_str("  </ModelVariables>\n  <ModelStructure>\n");
    let ms = model_structure(md);
    section(&mut out, "    ", "Outputs", &ms.outputs, |out, (index, dependencies)| {
        let _ = write!(out, "      <Unknown index=\"{index}\"");
        if let Some(d) = dependencies {
            let list: Vec<String> = d.iter().map(usize::to_string).collect();
            let _ = write!(out, " dependencies=\"{}\"", list.join(" "));
        }
        out.push_str("/>\n");
    });
    section(&mut out, "    ", "InitialUnknowns", &ms.initial_unknowns, |out, index| {
        let _ = writeln!(out, "      <Unknown index=\"{index}\"/>");
    });
    out.push_str("  </ModelStructure>\n</fmiModelDescription>\n");
    out
}
