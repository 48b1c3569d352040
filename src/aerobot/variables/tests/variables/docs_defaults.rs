//! The documented defaults are the variable table's: the default tables of docs/model.md
//! (section 8) and docs/venus-sizing.md (section 10) are generated from [`table`] with the
//! model's defaults and the Venus preset, between markers. This test fails when a default
//! cell differs from the table, when a parameter or input is missing or a row names no
//! variable, so a default cannot drift from its documentation.
//!
//! `AEROBOT_BLESS_DOCS=1 cargo test -p aerobot-variables --test variables docs_defaults` rewrites
//! the generated cells (each row's last, hand-written cell, its source or reason, is kept;
//! a new row starts with the variable's description). tests/e2e/test_venus_design.py
//! compares the same cells with the built FMUs' modelDescription.xml.

use std::collections::BTreeMap;

use aerobot_physics::ModelValues;
use aerobot_variables::{enumerations, load_preset, table};
use model_description::{Causality, Entry, Value};

fn venus() -> ModelValues {
    testkit::preset("venus", load_preset)
}

/// A value as the docs write it: Reals in the variable's unit with Rust's shortest
/// round-trip digits, enumerations by item name, Strings quoted.
fn cell(e: &Entry<ModelValues>, v: &ModelValues) -> String {
    match e.get(v) {
        Value::Real(x) => format!("{x}"),
        Value::Boolean(b) => format!("{b}"),
        Value::String(s) => format!("\"{s}\""),
        Value::Integer(i) => match e.var_type() {
            model_description::VarType::Enumeration(t) => {
                let types = enumerations();
                let ty = types.iter().find(|ty| ty.name == t).expect("declared type");
                ty.items
                    .iter()
                    .find(|it| it.value == i)
                    .map(|it| it.name.to_string())
                    .unwrap_or(i.to_string())
            }
            _ => format!("{i}"),
        },
    }
}

fn documented(e: &Entry<ModelValues>) -> bool {
    matches!(e.causality, Causality::Parameter | Causality::Input)
}

/// One generated block: its marker name, header, which variables and which value columns.
struct Block {
    id: &'static str,
    header: &'static str,
    rows: Vec<(&'static str, String, Vec<String>)>, // name, unit, value cells
}

fn blocks() -> Vec<(&'static str, Block)> {
    let nevada = ModelValues::default();
    let venus = venus();
    let unit = |e: &Entry<ModelValues>| e.unit.unwrap_or("").to_string();
    let model = Block {
        id: "defaults",
        header: "| variable | unit | `aerobot.fmu` (Nevada) | `aerobot-venus.fmu` | source / reason |\n|---|---|---|---|---|",
        rows: table()
            .iter()
            .filter(|e| documented(e))
            .map(|e| (e.name, unit(e), vec![cell(e, &nevada), cell(e, &venus)]))
            .collect(),
    };
    let preset = Block {
        id: "venus-preset",
        header: "| variable | unit | Venus preset | section |\n|---|---|---|---|",
        rows: table()
            .iter()
            .filter(|e| documented(e) && e.get(&nevada) != e.get(&venus))
            .map(|e| (e.name, unit(e), vec![cell(e, &venus)]))
            .collect(),
    };
    vec![("docs/model.md", model), ("docs/venus-sizing.md", preset)]
}

fn markers(id: &str) -> (String, String) {
    (
        format!("<!-- generated: {id} (src/aerobot/variables/tests/variables/docs_defaults.rs) -->"),
        format!("<!-- end generated: {id} -->"),
    )
}

/// The cells of a Markdown table row, trimmed (no escaped pipes in these tables).
fn cells(line: &str) -> Vec<String> {
    let s = line.trim().trim_start_matches('|').trim_end_matches('|');
    s.split('|').map(|c| c.trim().to_string()).collect()
}

/// The block's text in `doc`: (before, inside, after).
fn split<'a>(doc: &'a str, id: &str, path: &str) -> (&'a str, &'a str, &'a str) {
    let (begin, end) = markers(id);
    let a = doc.find(&begin).unwrap_or_else(|| panic!("{path}: marker {begin} missing"));
    let inner = a + begin.len();
    let b = doc[inner..].find(&end).unwrap_or_else(|| panic!("{path}: marker {end} missing")) + inner;
    (&doc[..inner], &doc[inner..b], &doc[b..])
}

fn render(block: &Block, reasons: &BTreeMap<String, String>) -> String {
    let mut s = format!("\n{}\n", block.header);
    for (name, unit, values) in &block.rows {
        let e = table().iter().find(|e| e.name == *name).unwrap();
        let reason = reasons.get(*name).cloned().unwrap_or_else(|| e.description.to_string());
        s += &format!("| `{name}` | {unit} | {} | {reason} |\n", values.join(" | "));
    }
    s
}

#[test]
fn documented_defaults_are_the_variable_tables() {
    let bless = std::env::var_os("AEROBOT_BLESS_DOCS").is_some();
    let mut failures = Vec::new();
    for (path, block) in blocks() {
        let file = testkit::repo_root().join(path);
        let doc = std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("{path}: {e}"));
        let (before, inside, after) = split(&doc, block.id, path);
        let ncols = 3 + block.rows[0].2.len();
        let mut documented_rows: BTreeMap<String, Vec<String>> = BTreeMap::new();
        for line in inside.lines().filter(|l| l.trim_start().starts_with("| `")) {
            let c = cells(line);
            let name = c[0].trim_matches('`').to_string();
            if c.len() != ncols {
                failures.push(format!("{path}: row {name}: {} cells, expected {ncols}", c.len()));
            }
            documented_rows.insert(name, c);
        }
        let reasons: BTreeMap<String, String> =
            documented_rows.iter().filter_map(|(k, c)| c.last().map(|r| (k.clone(), r.clone()))).collect();
        for (name, unit, values) in &block.rows {
            match documented_rows.get(*name) {
                None => failures.push(format!("{path}: `{name}` is not documented")),
                Some(c) => {
                    let want: Vec<&str> =
                        std::iter::once(unit.as_str()).chain(values.iter().map(String::as_str)).collect();
                    let got: Vec<&str> = c.iter().skip(1).take(want.len()).map(String::as_str).collect();
                    if got != want {
                        failures
                            .push(format!("{path}: `{name}`: documented {got:?}, the table says {want:?}"));
                    }
                }
            }
        }
        for name in documented_rows.keys() {
            if !block.rows.iter().any(|(n, _, _)| n == name) {
                failures.push(format!("{path}: row `{name}` is not a variable of this block"));
            }
        }
        if bless {
            let text = format!("{before}{}{after}", render(&block, &reasons));
            std::fs::write(&file, text).unwrap();
        }
    }
    if bless {
        return;
    }
    assert!(
        failures.is_empty(),
        "documented defaults differ from the variable table (AEROBOT_BLESS_DOCS=1 rewrites them):\n{}",
        failures.join("\n")
    );
}

#[test]
fn a_changed_default_is_caught() {
    // The check compares cells, not files: a default that changes changes its cell.
    let nevada = ModelValues::default();
    let mut other = nevada.clone();
    other.params.dp_sp_max += 1.0;
    let e = table().iter().find(|e| e.name == "dP_SP_max").unwrap();
    assert_ne!(cell(e, &nevada), cell(e, &other));
    assert_eq!(cells("| `a` | Pa | 1 | x |"), ["`a`", "Pa", "1", "x"]);
}
