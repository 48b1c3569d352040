//! The aerobot-specific part of fmu-build: which presets become which FMUs, where the
//! documentation comes from, and how a preset becomes an [`FmuContents`].

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use aerobot_physics::ModelValues;
use aerobot_variables::{parse_preset, preset_description, variables};
use model_description::Causality;

use crate::docs::{index_html, start_text, DesignPoint};
use crate::package::FmuContents;
use crate::references::Document;

/// The FMUs `fmu-build` writes with no arguments: preset (relative to the repository
/// root) -> file name in `<target>/fmu/`.
pub const DEFAULT_BUILDS: &[(&str, &str)] =
    &[("presets/nevada.toml", "aerobot.fmu"), ("presets/venus.toml", "aerobot-venus.fmu")];

/// The cargo package of the FMU's shared library, and its `[lib]` name (cargo names the
/// cdylib after it: `libaerobot.so`, `aerobot.dll`).
pub const PACKAGE: &str = "aerobot-fmu";
pub const CRATE_NAME: &str = "aerobot";

/// Where the model documentation lives: `docs/model.md`, then the section files
/// `docs/model-*.md` in name order, then `docs/environment.md`: the built-in environment
/// the aerobot flies in, which the model text cites throughout.
pub fn model_doc_files(root: &Path) -> Vec<PathBuf> {
    let docs = root.join("docs");
    let mut files = Vec::new();
    let main = docs.join("model.md");
    if main.is_file() {
        files.push(main);
    }
    let mut sections: Vec<PathBuf> = std::fs::read_dir(&docs)
        .map(|rd| {
            rd.filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| {
                    p.file_name()
                        .and_then(|n| n.to_str())
                        .is_some_and(|n| n.starts_with("model-") && n.ends_with(".md"))
                })
                .collect()
        })
        .unwrap_or_default();
    sections.sort();
    files.extend(sections);
    files.extend(Some(docs.join("environment.md")).filter(|f| f.is_file()));
    files
}

/// The FMU for one preset: modelDescription.xml from the variable table with the
/// preset's values as start values, documentation/index.html, resources/preset.toml
/// (the preset verbatim, for people), resources/start-values.bin (its values, which the
/// binary loads at instantiation), and the libraries (by FMI platform folder).
pub fn contents(
    preset_text: &str,
    binaries: BTreeMap<String, Vec<u8>>,
    doc_sections: &[Document],
) -> Result<FmuContents, String> {
    let preset = parse_preset(preset_text)?;
    let md = preset_description(&preset);

    // What makes this design point: the parameters and inputs that differ from the
    // model's defaults (the Nevada prototype).
    let reference = ModelValues::default();
    let reference_md = preset_description(&aerobot_variables::Preset::of(reference.clone()));
    let differences = variables(&preset.values)
        .iter()
        .zip(variables(&reference).iter())
        .filter(|(a, b)| matches!(a.causality, Causality::Parameter | Causality::Input) && a.start != b.start)
        .map(|(a, b)| (a.name.to_string(), start_text(&md, a), start_text(&reference_md, b)))
        .collect();
    let design = DesignPoint {
        name: preset.name.clone(),
        description: preset.description.clone(),
        differences,
        reference_name: "Nevada prototype (model default)".into(),
        preset_text: preset_text.to_string(),
        preset_keys: aerobot_variables::table()
            .iter()
            .map(|e| (e.name.to_string(), e.path.to_string()))
            .collect(),
    };
    let html = index_html(&md, Some(&design), doc_sections);

    Ok(FmuContents {
        model_description: md,
        binaries,
        documentation: BTreeMap::from([("index.html".to_string(), html.into_bytes())]),
        resources: BTreeMap::from([
            ("preset.toml".to_string(), preset_text.as_bytes().to_vec()),
            (fmi2::start_values::FILE.to_string(), fmi2::start_values::encode(&preset.values)),
        ]),
        extra: BTreeMap::new(),
    })
}
