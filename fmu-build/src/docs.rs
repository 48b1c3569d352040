//! `documentation/index.html`: the model documentation (Markdown from `docs/`) and a
//! generated table of every variable, from the same [`ModelDescription`] as the XML.
//! Self-contained: inline CSS, no scripts, nothing fetched when it is viewed.

use std::collections::BTreeMap;
use std::fmt::Write;

use model_description::xml::{escape, real};
use model_description::{Causality, ModelDescription, Value, VarType, Variable};
use pulldown_cmark::{html, Options, Parser};

use crate::references::{rewrite_paths, Document, REPOSITORY_NOTE};

/// Markdown to HTML (tables, footnotes, strikethrough, math spans kept as text), with its
/// references to repository files rewritten for a page that inlines the documents
/// `inlined` ([`crate::references`]).
pub fn markdown_to_html(markdown: &str, inlined: &[String]) -> String {
    let options = Options::ENABLE_TABLES
        | Options::ENABLE_FOOTNOTES
        | Options::ENABLE_STRIKETHROUGH
        | Options::ENABLE_MATH
        | Options::ENABLE_HEADING_ATTRIBUTES;
    let mut out = String::new();
    html::push_html(&mut out, rewrite_paths(Parser::new_ext(markdown, options), inlined).into_iter());
    out
}

/// A design point shown at the top of the page.
#[derive(Clone, Debug, Default)]
pub struct DesignPoint {
    pub name: String,
    pub description: String,
    /// (variable, value as text, value of the reference design as text) for the
    /// parameters that differ from the reference design.
    pub differences: Vec<(String, String, String)>,
    pub reference_name: String,
    /// The preset file as packaged in resources/.
    pub preset_text: String,
    /// FMU variable name -> its key in a preset file (`params.r_sp`), shown as a column.
    pub preset_keys: BTreeMap<String, String>,
}

const STYLE: &str = "body{font-family:system-ui,sans-serif;max-width:90em;margin:2em auto;\
padding:0 1em;line-height:1.45;color:#222}table{border-collapse:collapse;margin:1em 0}\
td,th{border:1px solid #bbb;padding:.25em .5em;vertical-align:top;text-align:left}\
th{background:#eee}code,pre,.math{font-family:ui-monospace,monospace}pre{background:#f6f6f6;\
padding:.6em;overflow-x:auto}.math{font-style:italic}td.num{text-align:right;white-space:nowrap}td.desc{min-width:22em}\
h2{border-bottom:1px solid #ccc;padding-bottom:.2em}.small{font-size:.9em;color:#555}.repo{color:#666}";

/// Text of a start value, with the display-unit form where one is declared
/// ("0.5235987755982988 rad = 30 deg"), and enumeration items by name.
pub fn start_text(md: &ModelDescription, v: &Variable) -> String {
    let Some(start) = &v.start else { return String::new() };
    match (start, v.var_type) {
        (Value::Real(x), _) => {
            let mut s = short(*x);
            if let (Some(u), Some(d)) = (v.unit, v.display_unit) {
                if let Some(du) = md
                    .units
                    .iter()
                    .find(|x| x.name == u)
                    .and_then(|unit| unit.display_units.iter().find(|du| du.name == d))
                {
                    let shown = du.factor * x + du.offset;
                    let _ = write!(s, " ({} {d})", short(shown));
                }
            }
            s
        }
        (Value::Integer(i), VarType::Enumeration(t)) => md
            .enumerations
            .iter()
            .find(|e| e.name == t)
            .and_then(|e| e.items.iter().find(|it| it.value == *i))
            .map(|it| format!("{} ({i})", it.name))
            .unwrap_or_else(|| i.to_string()),
        (Value::Integer(i), _) => i.to_string(),
        (Value::Boolean(b), _) => b.to_string(),
        (Value::String(s), _) => s.clone(),
    }
}

/// A number for people: 6 significant digits, no trailing zeros, scientific notation
/// outside 1e-3..1e6 ("1.3e-4", "0.523599", "14000"). The XML keeps the exact value.
pub fn short(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return if x == 0.0 { "0".into() } else { real(x) };
    }
    let mag = x.abs().log10().floor() as i32;
    if !(-3..6).contains(&mag) {
        let s = format!("{x:.5e}");
        let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
        let m = if m.contains('.') { m.trim_end_matches('0').trim_end_matches('.') } else { m };
        return format!("{m}e{e}");
    }
    let s = format!("{x:.*}", (5 - mag).max(0) as usize);
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

fn type_text(v: &Variable) -> String {
    match v.var_type {
        VarType::Enumeration(t) => format!("Enumeration {t}, {}", v.variability.as_str()),
        t => format!("{t:?}, {}", v.variability.as_str()),
    }
}

fn opt(x: Option<f64>) -> String {
    x.map(short).unwrap_or_default()
}

/// The variable table, one section per causality; with a preset-key column when
/// `preset_keys` is given.
pub fn variable_tables(md: &ModelDescription, preset_keys: Option<&BTreeMap<String, String>>) -> String {
    let mut out = String::new();
    for (title, causality) in [
        ("Inputs", Causality::Input),
        ("Parameters", Causality::Parameter),
        ("Calculated parameters", Causality::CalculatedParameter),
        ("Outputs", Causality::Output),
        ("Local variables", Causality::Local),
    ] {
        let vars: Vec<&Variable> = md.variables.iter().filter(|v| v.causality == causality).collect();
        if vars.is_empty() {
            continue;
        }
        let _ = writeln!(out, "<h3>{title} ({})</h3>", vars.len());
        let outputs = causality == Causality::Output;
        if outputs {
            // The ModelStructure dependencies (the same declaration the XML is written from).
            out.push_str(
                "<p>Depends on: the inputs an output changes with when they are set, before the \
next step (<code>ModelStructure/Outputs</code> <code>dependencies</code>); none: it changes only \
through a step.</p>\n",
            );
        }
        out.push_str(
            "<table>\n<tr><th>Name</th><th>VR</th><th>Type</th>\
<th>Unit</th><th>Start</th><th>Min</th><th>Max</th><th>Description</th>",
        );
        if outputs {
            out.push_str("<th>Depends on</th>");
        }
        if preset_keys.is_some() {
            out.push_str("<th>Preset key</th>");
        }
        out.push_str("</tr>\n");
        for v in vars {
            let _ = writeln!(
                out,
                "<tr id=\"var-{name}\"><td><code>{name}</code></td><td class=\"num\">{vr}</td>\
<td>{ty}</td><td>{unit}</td><td class=\"num\">{start}</td><td class=\"num\">{min}</td>\
<td class=\"num\">{max}</td><td class=\"desc\">{desc}</td>{deps}{key}</tr>",
                name = escape(v.name),
                vr = v.value_reference,
                ty = escape(&type_text(v)),
                unit = escape(v.unit.unwrap_or("")),
                start = escape(&start_text(md, v)),
                min = opt(v.min),
                max = opt(v.max),
                desc = escape(v.description),
                deps = if outputs {
                    let text = match md.feedthrough.inputs_of(v.name) {
                        Some([]) => "none".to_string(),
                        Some(inputs) => inputs.join(", "),
                        None => "every input".to_string(),
                    };
                    format!("<td class=\"small\">{}</td>", escape(&text))
                } else {
                    String::new()
                },
                key = match preset_keys {
                    Some(keys) if v.causality != Causality::Output => format!(
                        "<td class=\"small\"><code>{}</code></td>",
                        escape(keys.get(v.name).map(String::as_str).unwrap_or(""))
                    ),
                    Some(_) => "<td></td>".to_string(),
                    None => String::new(),
                },
            );
        }
        out.push_str("</table>\n");
    }
    if !md.enumerations.is_empty() {
        out.push_str("<h3>Enumerations</h3>\n<table>\n<tr><th>Type</th><th>Item</th><th>Value</th><th>Meaning</th></tr>\n");
        for e in &md.enumerations {
            for it in &e.items {
                let _ = writeln!(
                    out,
                    "<tr><td>{}</td><td><code>{}</code></td><td class=\"num\">{}</td><td>{}</td></tr>",
                    escape(e.name),
                    escape(it.name),
                    it.value,
                    escape(it.description)
                );
            }
        }
        out.push_str("</table>\n");
    }
    out
}

/// The whole page. `sections` are Markdown documents, rendered in order, each at its
/// anchor ([`Document::anchor`]); then the coupling recipe and the variables.
pub fn index_html(md: &ModelDescription, design: Option<&DesignPoint>, sections: &[Document]) -> String {
    let mut out = String::with_capacity(128 * 1024);
    let coupling = crate::coupling::recipe_html(md.model_identifier);
    let title = match design {
        Some(d) if !d.name.is_empty() => format!("{} FMU: {}", md.model_name, d.name),
        _ => format!("{} FMU", md.model_name),
    };
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{t}</title>\n\
<style>{STYLE}</style>\n</head>\n<body>\n<h1>{t}</h1>\n<p>{desc}</p>\n\
<p class=\"small\">FMI 2.0 Co-Simulation, modelIdentifier <code>{id}</code>, GUID <code>{guid}</code>, \
generated by {tool}. Default experiment: {start} s to {stop} s, step {step} s, tolerance {tol}.</p>\n\
<p>{nav}<a href=\"#model\">Model</a>{coupling_nav} · <a href=\"#variables\">Variables</a></p>\n",
        t = escape(&title),
        desc = escape(&md.description),
        id = escape(md.model_identifier),
        guid = escape(&md.guid),
        tool = escape(md.generation_tool),
        start = real(md.default_experiment.start_time),
        stop = real(md.default_experiment.stop_time),
        step = real(md.default_experiment.step_size),
        tol = real(md.default_experiment.tolerance),
        nav = if design.is_some() { "<a href=\"#design-point\">Design point</a> · " } else { "" },
        coupling_nav = if coupling.is_empty() { "" } else { " · <a href=\"#coupling\">Coupling</a>" },
    );
    if let Some(d) = design {
        let _ = writeln!(
            out,
            "<h2 id=\"design-point\">Design point: {}</h2>\n<p>{}</p>",
            escape(&d.name),
            escape(&d.description)
        );
        if d.differences.is_empty() {
            let _ = writeln!(
                out,
                "<p>Every parameter and input has the default of the {} design.</p>",
                escape(&d.reference_name)
            );
        } else {
            let _ = writeln!(
                out,
                "<p>Start values that differ from the {} design:</p>\n<table>\n\
<tr><th>Variable</th><th>This design</th><th>{}</th></tr>",
                escape(&d.reference_name),
                escape(&d.reference_name)
            );
            for (name, here, reference) in &d.differences {
                let _ = writeln!(
                    out,
                    "<tr><td><a href=\"#var-{n}\"><code>{n}</code></a></td>\
<td class=\"num\">{}</td><td class=\"num\">{}</td></tr>",
                    escape(here),
                    escape(reference),
                    n = escape(name)
                );
            }
            out.push_str("</table>\n");
        }
        let _ = writeln!(
            out,
            "<p>The preset file, packaged as <code>resources/preset.toml</code> \
(the FMU's binary loads the same start values from <code>resources/start-values.bin</code>):</p>\n<pre>{}</pre>",
            escape(&d.preset_text)
        );
    }
    if sections.is_empty() {
        out.push_str(
            "<h2 id=\"model\">Model</h2>\n<p>No model documentation was found when this FMU was built.</p>\n",
        );
    } else {
        // The Markdown brings its own headings.
        out.push_str("<div id=\"model\"></div>\n");
    }
    let inlined: Vec<String> = sections.iter().map(|d| d.file.clone()).collect();
    for d in sections {
        let _ = writeln!(out, "<div id=\"{}\"></div>", escape(&d.anchor()));
        out.push_str(&markdown_to_html(&d.markdown, &inlined));
    }
    out.push_str(&coupling);
    out.push_str(
        "<h2 id=\"variables\">Variables</h2>\n<p>Every variable of the FMU, generated from the \
same table as modelDescription.xml and the binary's get/set dispatch. Values in parentheses are in the \
display unit.</p>\n",
    );
    out.push_str(&variable_tables(md, design.map(|d| &d.preset_keys)));
    let _ = writeln!(
        out,
        "<h2 id=\"{REPOSITORY_NOTE}\">Repository files</h2>\n<p class=\"small\">Names in grey, such as \
<span class=\"repo\">docs/robustness.md</span>, are files of the aerobot.fmu source repository that \
the text cites as its sources; they are not in this FMU, and nothing on this page needs them.</p>"
    );
    out.push_str("</body>\n</html>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::short;

    #[test]
    fn short_numbers() {
        for (x, s) in [
            (0.0, "0"),
            (0.5235987755982988, "0.523599"),
            (14000.0, "14000"),
            (1.3e-4, "1.3e-4"),
            (std::f64::consts::PI, "3.14159"),
            (-119.06, "-119.06"),
            (1e-6, "1e-6"),
            (2.5, "2.5"),
            (1.25e7, "1.25e7"),
            (0.007, "0.007"),
            (600.0, "600"),
        ] {
            assert_eq!(short(x), s, "{x}");
        }
    }
}
