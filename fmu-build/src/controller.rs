//! The controller-specific part of fmu-build: the altitude-hold controller's cdylib and
//! its FMU (`target/fmu/controller.fmu`), in the aerobot's pattern (docs/controller.md).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use controller_physics::{Params, Values};
use fmi2::start_values;

use crate::docs::index_html;
use crate::package::FmuContents;
use crate::references::Document;

/// The cargo package of the controller's shared library and its `[lib]` name.
pub const PACKAGE: &str = "controller-fmu";
pub const CRATE_NAME: &str = "controller";

/// The file name in `<target>/fmu/`.
pub const FMU_FILE: &str = "controller.fmu";

/// The controller's documentation: `docs/controller.md`.
pub fn doc_file(root: &Path) -> PathBuf {
    root.join("docs").join("controller.md")
}

/// The documentation's Markdown: [`doc_file`].
pub fn doc_sections(root: &Path) -> Result<Vec<Document>, String> {
    Ok(vec![Document::read(&doc_file(root))?])
}

/// The start values of the controller of `preset`'s aerobot (`None`: the model's default
/// aerobot): its ratings (`Params::for_aerobot`), the other parameters the defaults.
pub fn values(preset: Option<&aerobot_variables::Preset>) -> Values {
    let params = preset.map(|p| Params::for_aerobot(&p.values.params)).unwrap_or_default();
    Values { params, ..Values::default() }
}

/// The controller FMU for `preset`'s aerobot (`None`: `controller.fmu`, the built-in start
/// values): modelDescription.xml and documentation/index.html from the variable table with
/// [`values`] as start values (and the preset's name and description in the model's),
/// the libraries (by FMI platform folder), and for a preset its start values in
/// `resources/start-values.bin`, which the binary loads.
pub fn contents(
    preset: Option<&aerobot_variables::Preset>,
    binaries: BTreeMap<String, Vec<u8>>,
    doc_sections: &[Document],
) -> FmuContents {
    let values = values(preset);
    let mut md = controller_variables::description(&values);
    let mut resources = BTreeMap::new();
    if let Some(p) = preset {
        md = md.with_design_point(&p.name, &p.description);
        resources.insert(start_values::FILE.to_string(), start_values::encode(&values));
    }
    let html = index_html(&md, None, doc_sections);
    FmuContents {
        model_description: md,
        binaries,
        documentation: BTreeMap::from([("index.html".to_string(), html.into_bytes())]),
        resources,
        extra: BTreeMap::new(),
    }
}

/// Builds the controller's cdylib with `build_platforms` (the aerobot's platforms and
/// checks) and writes `<target>/fmu/controller.fmu` with its reference results
/// ([`crate::reference`]).
pub fn build(
    root: &Path,
    target: &Path,
    build_platforms: impl FnOnce(&str, &str) -> Result<BTreeMap<String, Vec<u8>>, String>,
) -> Result<(), String> {
    let binaries = build_platforms(PACKAGE, CRATE_NAME)?;
    let mut c = contents(None, binaries, &doc_sections(root)?);
    c.extra = crate::reference::extra_files(root, FMU_FILE.trim_end_matches(".fmu"))?;
    let out = target.join("fmu").join(FMU_FILE);
    let size = crate::package::write_fmu(&c, &out)?;
    println!(
        "wrote {} ({size} bytes; {} variables; GUID {}; binaries {})",
        out.display(),
        c.model_description.variables.len(),
        c.model_description.guid,
        c.binaries.keys().cloned().collect::<Vec<_>>().join(", ")
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn guid_of_the_xml_is_the_binarys() {
        let c = contents(None, BTreeMap::new(), &[]);
        assert_eq!(c.model_description.guid, controller_variables::guid(&Values::default()));
        assert_eq!(c.model_description.model_identifier, CRATE_NAME);
        assert!(c.resources.is_empty(), "controller.fmu carries no start values");
    }

    #[test]
    fn a_design_points_controller_carries_its_aerobots_ratings() {
        let p = aerobot_variables::parse_preset(&testkit::preset_text("venus")).unwrap();
        let c = contents(Some(&p), BTreeMap::new(), &[]);
        let baked: Values =
            start_values::decode(&c.resources[start_values::FILE], |v: &Values| v.params.check()).unwrap();
        assert_eq!(baked, values(Some(&p)));
        assert_eq!(baked.params.dp_sp_max, p.values.params.dp_sp_max);
        assert_eq!(baked.params.dp_sp_min, p.values.params.dp_vent_linear);
        assert_eq!(c.model_description.guid, controller_variables::guid(&baked));
        assert_ne!(c.model_description.guid, controller_variables::guid(&Values::default()));
        assert!(c.model_description.description.contains(&format!("design point: {}", p.name)));
        let start =
            |name: &str| c.model_description.variables.iter().find(|v| v.name == name).unwrap().start.clone();
        assert_eq!(start("dP_SP_max"), Some(model_description::Value::Real(p.values.params.dp_sp_max)));
    }
}
