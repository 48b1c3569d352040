//! Generic FMU packaging: a model description, a shared library and resources, zipped
//! reproducibly. Nothing here knows which model it packages.
//!
//! Reproducible means: the same inputs give a byte-identical archive. Entries are
//! written in sorted order (directories first within each path), every timestamp is the
//! zip epoch 1980-01-01 00:00:00, permissions are fixed (0644 files, 0755 directories),
//! no extra fields, and deflate runs at a fixed setting with pinned pure-Rust backends.
//! Files are deflated by zopfli, whose streams are plain deflate and smaller than zlib's best
//! (docs/performance.md, "What an FMU costs to ship"); an FMU inside an SSP is stored as it is.

use std::collections::BTreeMap;
use std::io::{Cursor, Write};
use std::path::Path;

use model_description::{xml, ModelDescription};
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

/// The FMI 2.0 platform folder of this build (`binaries/<platform>/`).
pub fn platform() -> Result<&'static str, String> {
    match (std::env::consts::OS, std::env::consts::ARCH) {
        ("linux", "x86_64") => Ok("linux64"),
        ("linux", "x86") => Ok("linux32"),
        ("windows", "x86_64") => Ok("win64"),
        ("windows", "x86") => Ok("win32"),
        ("macos", "x86_64") => Ok("darwin64"),
        (os, arch) => Err(format!("no FMI 2.0 platform name for {os}/{arch}")),
    }
}

/// The file extension of a shared library on a platform folder.
pub fn library_extension(platform: &str) -> &'static str {
    match platform {
        p if p.starts_with("win") => "dll",
        p if p.starts_with("darwin") => "dylib",
        _ => "so",
    }
}

/// The symbols every FMI 2.0 Co-Simulation library must export (the fmi2 layer's list);
/// checked by name in the library's bytes so that a wrong file (a stale build, the rlib) is
/// not packaged.
pub const REQUIRED_SYMBOLS: &[&str] = &fmi2::EXPORTED_FUNCTIONS;

/// The missing FMI symbol names of a library image, if any.
pub fn missing_symbols(library: &[u8]) -> Vec<&'static str> {
    REQUIRED_SYMBOLS
        .iter()
        .copied()
        .filter(|s| {
            // Whole names only: "fmi2GetReal" must not be found inside "fmi2GetRealStatus".
            let needle = s.as_bytes();
            !library
                .windows(needle.len() + 1)
                .any(|w| &w[..needle.len()] == needle && !w[needle.len()].is_ascii_alphanumeric())
        })
        .collect()
}

/// Everything that goes into one FMU.
#[derive(Clone, Debug)]
pub struct FmuContents {
    pub model_description: ModelDescription,
    /// The shared library images by FMI platform folder (`linux64`, `win64`, ...); each is
    /// packaged as `binaries/<platform>/<modelIdentifier>.<ext>`.
    pub binaries: BTreeMap<String, Vec<u8>>,
    /// Files under `documentation/` (relative path -> bytes); `index.html` is the entry.
    pub documentation: BTreeMap<String, Vec<u8>>,
    /// Files under `resources/`.
    pub resources: BTreeMap<String, Vec<u8>>,
    /// Files under `extra/` (layered standards' folders, e.g. the reference results, which
    /// fmu-build's `reference` module packs). Not read by the binary and not part of the GUID.
    pub extra: BTreeMap<String, Vec<u8>>,
}

/// The archive's files, by path inside the zip.
pub fn archive_files(c: &FmuContents) -> Result<BTreeMap<String, Vec<u8>>, String> {
    if c.binaries.is_empty() {
        return Err("no binary for any platform".into());
    }
    // Every output must get its `dependencies` (no "depends on every input" by omission).
    xml::check(&c.model_description)?;
    let mut files = BTreeMap::new();
    files.insert("modelDescription.xml".to_string(), xml::to_xml(&c.model_description).into_bytes());
    for (platform, library) in &c.binaries {
        let missing = missing_symbols(library);
        if missing.len() == REQUIRED_SYMBOLS.len() {
            return Err(format!(
                "the {platform} library exports none of the FMI 2.0 functions (is it the FMU's \
                 cdylib, built with the fmi2 export?)"
            ));
        }
        if !missing.is_empty() {
            return Err(format!(
                "the {platform} library does not export the FMI 2.0 functions {} (is it the cdylib?)",
                missing.join(", ")
            ));
        }
        crate::platform::check_binary(platform, library, REQUIRED_SYMBOLS)
            .map_err(|e| format!("{platform}: {e}"))?;
        files.insert(
            format!(
                "binaries/{platform}/{}.{}",
                c.model_description.model_identifier,
                library_extension(platform)
            ),
            library.clone(),
        );
    }
    for (dir, map) in [("documentation", &c.documentation), ("resources", &c.resources), ("extra", &c.extra)]
    {
        for (path, bytes) in map {
            if path.is_empty() || path.starts_with('/') || path.split('/').any(|p| p == "..") {
                return Err(format!("{dir}/{path}: not a relative path inside the FMU"));
            }
            files.insert(format!("{dir}/{path}"), bytes.clone());
        }
    }
    Ok(files)
}

/// Zopfli's iterations per file: a third of its default 15, for nearly all of the gain
/// (docs/performance.md, "What an FMU costs to ship").
pub const ZOPFLI_ITERATIONS: i64 = 5;

/// A reproducible zip of `files` (see the module comment).
pub fn zip_bytes(files: &BTreeMap<String, Vec<u8>>) -> Result<Vec<u8>, String> {
    let err = |e: zip::result::ZipError| format!("zip: {e}");
    let base = SimpleFileOptions::default().last_modified_time(DateTime::DEFAULT).system(zip::System::Unix);
    let file_opts = base
        .compression_method(CompressionMethod::Deflated)
        .compression_level(Some(9 + ZOPFLI_ITERATIONS))
        .unix_permissions(0o644);
    // An archive in the archive: deflating it again gains nothing.
    let stored_opts = file_opts.compression_method(CompressionMethod::Stored).compression_level(None);
    let dir_opts = base.compression_method(CompressionMethod::Stored).unix_permissions(0o755);

    // Directory entries (some importers and unzip tools expect them), then files; a
    // BTreeSet/BTreeMap keeps both sorted.
    let mut dirs = std::collections::BTreeSet::new();
    for path in files.keys() {
        let mut acc = String::new();
        let parts: Vec<&str> = path.split('/').collect();
        for part in &parts[..parts.len() - 1] {
            acc.push_str(part);
            acc.push('/');
            dirs.insert(acc.clone());
        }
    }
    let mut entries: Vec<(&str, Option<&[u8]>)> = dirs.iter().map(|d| (d.as_str(), None)).collect();
    entries.extend(files.iter().map(|(p, b)| (p.as_str(), Some(b.as_slice()))));
    entries.sort_by(|a, b| a.0.cmp(b.0));

    let mut zip = ZipWriter::new(Cursor::new(Vec::new()));
    for (path, bytes) in entries {
        match bytes {
            None => zip.add_directory(path.trim_end_matches('/'), dir_opts).map_err(err)?,
            Some(bytes) => {
                let opts = if path.ends_with(".fmu") { stored_opts } else { file_opts };
                zip.start_file(path, opts).map_err(err)?;
                zip.write_all(bytes).map_err(|e| format!("zip: {path}: {e}"))?;
            }
        }
    }
    Ok(zip.finish().map_err(err)?.into_inner())
}

/// Writes the FMU to `out`. Returns the archive's size in bytes.
pub fn write_fmu(c: &FmuContents, out: &Path) -> Result<u64, String> {
    write_zip(&archive_files(c)?, out)
}

/// Writes the reproducible zip of `files` to `out` (an FMU or an SSP) through a temporary
/// file renamed into place, so a reader never sees half an archive. Returns its size in bytes.
pub fn write_zip(files: &BTreeMap<String, Vec<u8>>, out: &Path) -> Result<u64, String> {
    let bytes = zip_bytes(files)?;
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    let mut tmp = out.as_os_str().to_owned();
    tmp.push(".part");
    let tmp = Path::new(&tmp);
    std::fs::write(tmp, &bytes).map_err(|e| format!("{}: {e}", tmp.display()))?;
    std::fs::rename(tmp, out).map_err(|e| format!("{}: {e}", out.display()))?;
    Ok(bytes.len() as u64)
}

/// Writes the FMU to `out` and prints and returns the line that says so (`from` names what
/// it was built from).
pub fn write_fmu_reporting(c: &FmuContents, out: &Path, from: &str) -> Result<String, String> {
    let size = write_fmu(c, out)?;
    let line = format!(
        "wrote {} ({size} bytes; {} variables; GUID {}; from {from}; binaries {})",
        out.display(),
        c.model_description.variables.len(),
        c.model_description.guid,
        c.binaries.keys().cloned().collect::<Vec<_>>().join(", ")
    );
    println!("{line}");
    Ok(line)
}
