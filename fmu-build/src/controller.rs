//! The controller-specific part of fmu-build: the altitude-hold controller's cdylib and
//! its FMU (`target/fmu/controller.fmu`), in the aerobot's pattern (docs/controller.md).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use controller_physics::Values;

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

/// The controller FMU: modelDescription.xml and documentation/index.html from the variable
/// table with the built-in start values (the limits of the model's default aerobot), and
/// the libraries (by FMI platform folder). No resources: the binary needs none.
pub fn contents(binaries: BTreeMap<String, Vec<u8>>, doc_sections: &[Document]) -> FmuContents {
    let md = controller_variables::description(&Values::default());
    let html = index_html(&md, None, doc_sections);
    FmuContents {
        model_description: md,
        binaries,
        documentation: BTreeMap::from([("index.html".to_string(), html.into_bytes())]),
        resources: BTreeMap::new(),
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
    let mut c = contents(binaries, &doc_sections(root)?);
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
        let c = contents(BTreeMap::new(), &[]);
        assert_eq!(c.model_description.guid, controller_variables::guid());
        assert_eq!(c.model_description.model_identifier, CRATE_NAME);
    }
}
