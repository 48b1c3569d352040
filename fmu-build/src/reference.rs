//! Reference results inside the FMUs, in the FMI layered standard for related files
//! (FMI-LS-REF, `org.fmi-standard.fmi-ls-ref`), as the Modelica Reference-FMUs ship them.
//!
//! The references are committed in [`DIR`]: for an FMU `<stem>.fmu`, `<stem>_out.csv`
//! (its outputs over the default experiment, every float written in full precision) and
//! `<stem>_settings.json` (start, stop, output interval, tolerance, the outputs, the fmpy
//! version and platform that made them). `scripts/reference` writes both by simulating
//! the freshly built FMU with fmpy; fmu-build only packs them, with the layered
//! standard's manifest, into `extra/org.fmi-standard.fmi-ls-ref/`. The folder is not read
//! by the binary and not part of the GUID (which covers the model description only), so
//! packing it changes neither. tests/e2e/test_reference.py replays every FMU with the
//! settings it carries and requires its reference to the bit.

use std::collections::BTreeMap;
use std::path::Path;

/// Where the references live, relative to the repository root.
pub const DIR: &str = "fmu-build/reference";

/// The layered standard's name: its folder under `extra/`.
pub const LS_NAME: &str = "org.fmi-standard.fmi-ls-ref";

/// The version of the layered standard the manifest follows (that of the
/// Reference-FMUs and of the standard's example manifest).
pub const LS_VERSION: &str = "1.0.0-alpha.1";

/// The manifest's `fmi-ls-description`, fixed by the layered standard's schema.
pub const LS_DESCRIPTION: &str =
    "Layered Standard providing information on related files included in an FMU.";

/// The reference CSV of an FMU (`<stem>.fmu`), as the Reference-FMUs name it.
pub fn csv_name(stem: &str) -> String {
    format!("{stem}_out.csv")
}

/// The settings that made the reference CSV.
pub fn settings_name(stem: &str) -> String {
    format!("{stem}_settings.json")
}

/// `fmi-ls-manifest.xml` for the reference of `<stem>.fmu`: the CSV (role `result`) and
/// its settings (role `configuration`), both beside the manifest.
pub fn manifest(stem: &str) -> String {
    let (csv, settings) = (csv_name(stem), settings_name(stem));
    format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n\
         <fmiReferences\n    \
         xmlns:fmi-ls=\"http://fmi-standard.org/fmi-ls-manifest\"\n    \
         fmi-ls:fmi-ls-name=\"{LS_NAME}\"\n    \
         fmi-ls:fmi-ls-version=\"{LS_VERSION}\"\n    \
         fmi-ls:fmi-ls-description=\"{LS_DESCRIPTION}\">\n    \
         <Related type=\"text/csv\" source=\"{csv}\" role=\"result\" description=\"Outputs of the default \
         experiment, simulated by fmpy with the settings of {settings}\"/>\n    \
         <Related type=\"application/json\" source=\"{settings}\" role=\"configuration\" \
         description=\"The settings that made {csv}: start, stop, output interval, tolerance, outputs, \
         simulator\"/>\n\
         </fmiReferences>\n"
    )
}

/// The files of `extra/` for `<stem>.fmu` (paths relative to `extra/`): the manifest, the
/// CSV and the settings from `<root>/`[`DIR`]. None when the FMU has no reference yet
/// (a warning: tests/e2e/test_reference.py then fails); an error when only half of it is
/// there.
pub fn extra_files(root: &Path, stem: &str) -> Result<BTreeMap<String, Vec<u8>>, String> {
    let dir = root.join(DIR);
    let read = |name: &str| -> Result<Option<Vec<u8>>, String> {
        let path = dir.join(name);
        match std::fs::read(&path) {
            Ok(bytes) => Ok(Some(bytes)),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(format!("{}: {e}", path.display())),
        }
    };
    let (csv, settings) = (csv_name(stem), settings_name(stem));
    match (read(&csv)?, read(&settings)?) {
        (None, None) => {
            eprintln!(
                "fmu-build: warning: {stem}.fmu has no reference results ({DIR}/{csv}); write them \
                 with scripts/reference"
            );
            Ok(BTreeMap::new())
        }
        (Some(c), Some(s)) => Ok(BTreeMap::from([
            (format!("{LS_NAME}/fmi-ls-manifest.xml"), manifest(stem).into_bytes()),
            (format!("{LS_NAME}/{csv}"), c),
            (format!("{LS_NAME}/{settings}"), s),
        ])),
        (c, _) => Err(format!(
            "{DIR}: {} without {} (write both with scripts/reference)",
            if c.is_some() { &csv } else { &settings },
            if c.is_some() { &settings } else { &csv }
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn manifest_names_both_files_and_the_standard() {
        let m = manifest("aerobot-venus");
        let doc = roxmltree::Document::parse(&m).unwrap();
        let root = doc.root_element();
        assert_eq!(root.tag_name().name(), "fmiReferences");
        let ns = "http://fmi-standard.org/fmi-ls-manifest";
        assert_eq!(root.attribute((ns, "fmi-ls-name")), Some(LS_NAME));
        assert_eq!(root.attribute((ns, "fmi-ls-version")), Some(LS_VERSION));
        assert_eq!(root.attribute((ns, "fmi-ls-description")), Some(LS_DESCRIPTION));
        let related: Vec<_> = root
            .children()
            .filter(|n| n.has_tag_name("Related"))
            .map(|n| {
                (n.attribute("source").unwrap(), n.attribute("role").unwrap(), n.attribute("type").unwrap())
            })
            .collect();
        assert_eq!(
            related,
            [
                ("aerobot-venus_out.csv", "result", "text/csv"),
                ("aerobot-venus_settings.json", "configuration", "application/json")
            ]
        );
    }

    #[test]
    fn half_a_reference_is_an_error() {
        let dir = std::env::temp_dir().join(format!("fmu-build-reference-{}", std::process::id()));
        std::fs::create_dir_all(dir.join(DIR)).unwrap();
        assert!(extra_files(&dir, "x").unwrap().is_empty(), "none: no files");
        std::fs::write(dir.join(DIR).join("x_out.csv"), "time\n0.0\n").unwrap();
        let e = extra_files(&dir, "x").unwrap_err();
        assert!(e.contains("x_out.csv without x_settings.json"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
