//! The environment FMU's part of fmu-build: which presets become which FMUs, where the
//! documentation comes from, and how a preset becomes an [`FmuContents`].
//!
//! `environment.fmu` carries no preset: its start values are the built-in Nevada defaults
//! (Flight 2). `environment-venus.fmu` is the same binary with
//! `presets/environment-venus.toml` in `resources/preset.toml`, which it loads at
//! instantiation (the aerobot's preset mechanism, with the environment table's keys).

use std::collections::BTreeMap;
use std::path::Path;

use environment_variables::{description, nevada, parse_preset, variables, Preset};
use model_description::Causality;

use crate::docs::{index_html, start_text, DesignPoint};
use crate::package::{write_fmu_reporting, FmuContents};
use crate::references::Document;

/// The FMUs written with no arguments: preset (relative to the repository root; `None` for
/// the built-in defaults) -> file name in `<target>/fmu/`.
pub const DEFAULT_BUILDS: &[(Option<&str>, &str)] =
    &[(None, "environment.fmu"), (Some("presets/environment-venus.toml"), "environment-venus.fmu")];

/// The cargo package of the FMU's shared library, and its `[lib]` name.
pub const PACKAGE: &str = "environment-fmu";
pub const CRATE_NAME: &str = "environment";

/// The documentation: the environment's physics, then the FMU's contract.
pub const DOC_FILES: &[&str] = &["docs/environment.md", "docs/environment-fmu.md"];

/// The FMU for a preset (`None`: the built-in defaults): modelDescription.xml from the
/// table with the preset's start values, documentation/index.html, the preset verbatim
/// in resources/preset.toml, and the libraries (by FMI platform folder).
pub fn contents(
    preset_text: Option<&str>,
    binaries: BTreeMap<String, Vec<u8>>,
    doc_sections: &[Document],
) -> Result<FmuContents, String> {
    let preset = match preset_text {
        Some(text) => parse_preset(text)?,
        None => nevada(),
    };
    let md = description(&preset);
    let design = preset_text.map(|text| design_point(&preset, text));
    let html = index_html(&md, design.as_ref(), doc_sections);
    let resources = match preset_text {
        Some(text) => BTreeMap::from([("preset.toml".to_string(), text.as_bytes().to_vec())]),
        None => BTreeMap::new(),
    };
    Ok(FmuContents {
        model_description: md,
        binaries,
        documentation: BTreeMap::from([("index.html".to_string(), html.into_bytes())]),
        resources,
        extra: BTreeMap::new(),
    })
}

/// What makes a preset's design point: the parameters and inputs that differ from the
/// Nevada defaults.
fn design_point(preset: &Preset, text: &str) -> DesignPoint {
    let md = description(preset);
    let reference = nevada();
    let reference_md = description(&reference);
    let differences = variables(&preset.values)
        .iter()
        .zip(variables(&reference.values).iter())
        .filter(|(a, b)| matches!(a.causality, Causality::Parameter | Causality::Input) && a.start != b.start)
        .map(|(a, b)| (a.name.to_string(), start_text(&md, a), start_text(&reference_md, b)))
        .collect();
    DesignPoint {
        name: preset.name.clone(),
        description: preset.description.clone(),
        differences,
        reference_name: "Nevada (Flight 2, the FMU's default)".into(),
        preset_text: text.to_string(),
        preset_keys: environment_variables::table()
            .iter()
            .filter(|e| e.settable())
            .map(|e| (e.name.to_string(), format!("values.{}", e.name)))
            .collect(),
    }
}

/// The documentation's Markdown, [`DOC_FILES`] in order.
pub fn doc_sections(root: &Path) -> Result<Vec<Document>, String> {
    DOC_FILES.iter().map(|f| Document::read(&root.join(f))).collect()
}

/// Writes the environment FMUs of [`DEFAULT_BUILDS`] into `<target>/fmu/` with these
/// libraries and their reference results ([`crate::reference`]); returns a line per FMU
/// written.
pub fn package_all(
    root: &Path,
    target: &Path,
    binaries: &BTreeMap<String, Vec<u8>>,
) -> Result<Vec<String>, String> {
    let sections = doc_sections(root)?;
    let mut lines = Vec::new();
    for (preset, file) in DEFAULT_BUILDS {
        let text = match preset {
            Some(p) => Some(std::fs::read_to_string(root.join(p)).map_err(|e| format!("{p}: {e}"))?),
            None => None,
        };
        let from = preset.unwrap_or("the built-in Nevada defaults");
        let mut c =
            contents(text.as_deref(), binaries.clone(), &sections).map_err(|e| format!("{from}: {e}"))?;
        c.extra = crate::reference::extra_files(root, file.trim_end_matches(".fmu"))?;
        lines.push(write_fmu_reporting(&c, &target.join("fmu").join(file), from)?);
    }
    Ok(lines)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_venus_preset_is_venus_at_55_km() {
        let text = testkit::preset_text("environment-venus");
        let p = parse_preset(&text).unwrap();
        assert_eq!((p.values.params.planet, p.values.params.t_offset), (aerobot_physics::Planet::Venus, 0.0));
        assert_eq!(p.values.inputs.z, 55_000.0);
        let d = design_point(&p, &text);
        assert!(d.differences.iter().any(|(n, here, _)| n == "planet" && here.starts_with("Venus")));
    }
}
