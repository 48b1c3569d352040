//! The command line of fmu-build.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use crate::aerobot::{contents, model_doc_files, CRATE_NAME, DEFAULT_BUILDS, PACKAGE};
use crate::environment;
use crate::package::{platform, write_fmu_reporting};
use crate::platform::{BuildError, GLIBC_BASELINE, LINUX64, PLATFORMS};
use crate::references::Document;

pub const USAGE: &str = "\
fmu-build: builds the aerobot cdylib and packages FMI 2.0 Co-Simulation FMUs

usage: cargo run --release -p fmu-build [-- OPTIONS]

With no options: builds the aerobot cdylib for every platform (linux64 against glibc
2.17 with cargo-zigbuild, win64 with mingw-w64; docs/platforms.md), then
  presets/nevada.toml -> <target>/fmu/aerobot.fmu
  presets/venus.toml  -> <target>/fmu/aerobot-venus.fmu
and the environment cdylib, packaged as
  (built-in Nevada defaults)     -> <target>/fmu/environment.fmu
  presets/environment-venus.toml -> <target>/fmu/environment-venus.fmu
and the controller cdylib -> <target>/fmu/controller.fmu (docs/controller.md), then the
SSP systems of those FMUs -> <target>/ssp/*.ssp (docs/system.md).
where <target> is $CARGO_TARGET_DIR or target/ in the repository. A platform whose
toolchain is missing is left out with a warning (linux64 then falls back to a host build).

options:
  --preset FILE    package this design-point preset (TOML) instead of the defaults
  --out FILE.fmu   where to write its aerobot FMU (default <target>/fmu/aerobot-<preset name>.fmu)
  --out DIR        write its whole system into DIR (a directory, or a path not ending in
                   .fmu), named after the preset file: <name>.fmu, <name>-environment.fmu
                   (the preset's site), <name>-controller.fmu, <name>-hold.ssp and
                   <name>-closed-loop.ssp (with <name>-coupled.fmu); docs/system.md
  --skip-cargo     do not run cargo; package the dist-profile libraries already built
  --lib PATH       package only this shared library, for this host's platform
                   (implies --skip-cargo)
  --all-platforms  fail unless every platform is built with its baseline toolchain (CI)
  --print-preset   print a complete preset (every parameter and input) for --preset,
                   or for the model defaults, and exit: the start of a new design point
  -h, --help       this text
";

/// Parsed command line.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Options {
    pub preset: Option<PathBuf>,
    pub out: Option<PathBuf>,
    pub skip_cargo: bool,
    pub lib: Option<PathBuf>,
    pub all_platforms: bool,
    pub print_preset: bool,
    pub help: bool,
}

pub fn parse_args(args: &[String]) -> Result<Options, String> {
    let mut o = Options::default();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut value = |flag: &str| {
            it.next().map(PathBuf::from).ok_or_else(|| format!("{flag} needs a value\n\n{USAGE}"))
        };
        match a.as_str() {
            "--preset" => o.preset = Some(value("--preset")?),
            "--out" => o.out = Some(value("--out")?),
            "--lib" => o.lib = Some(value("--lib")?),
            "--skip-cargo" => o.skip_cargo = true,
            "--all-platforms" => o.all_platforms = true,
            "--print-preset" => o.print_preset = true,
            "-h" | "--help" => o.help = true,
            other => return Err(format!("unknown argument {other:?}\n\n{USAGE}")),
        }
    }
    if o.out.is_some() && o.preset.is_none() {
        return Err("--out needs --preset (with no preset, both default FMUs are written)".into());
    }
    Ok(o)
}

/// The repository root (fmu-build lives in `<root>/fmu-build`), found at run time: from
/// `$CARGO_MANIFEST_DIR` (which `cargo run` sets to this checkout's fmu-build), else the
/// workspace above the current directory, else where the binary was compiled. A copied or
/// moved checkout whose `target/` came along thus builds its own sources into its own
/// `target/`, not the original's; a root other than the current directory's is said.
pub fn repository_root() -> PathBuf {
    let is_root =
        |dir: &Path| dir.join("fmu-build").join("Cargo.toml").is_file() && dir.join("Cargo.toml").is_file();
    let from_env = std::env::var_os("CARGO_MANIFEST_DIR")
        .map(PathBuf::from)
        .and_then(|m| m.parent().map(Path::to_path_buf))
        .filter(|d| is_root(d));
    let cwd = std::env::current_dir().ok();
    let from_cwd = cwd.as_deref().and_then(|c| c.ancestors().find(|d| is_root(d)).map(Path::to_path_buf));
    let compiled = Path::new(env!("CARGO_MANIFEST_DIR"));
    let root = from_env.or(from_cwd).unwrap_or_else(|| compiled.parent().unwrap_or(compiled).to_path_buf());
    let inside = |c: &Path| c.starts_with(&root) || root.starts_with(c);
    if !cwd.as_deref().is_some_and(inside) {
        eprintln!("fmu-build: building the checkout at {}", root.display());
    }
    root
}

/// Cargo's target directory: $CARGO_TARGET_DIR (relative to the current directory, as
/// cargo reads it) or `<root>/target`.
pub fn target_dir(root: &Path) -> PathBuf {
    match std::env::var_os("CARGO_TARGET_DIR") {
        Some(dir) if !dir.is_empty() => {
            let dir = PathBuf::from(dir);
            if dir.is_absolute() {
                dir
            } else {
                std::env::current_dir().map(|c| c.join(&dir)).unwrap_or(dir)
            }
        }
        _ => root.join("target"),
    }
}

/// `cargo build --release -p aerobot` in the repository (cargo from $CARGO, which
/// `cargo run` sets, so the same toolchain builds both): the host build, packaged as
/// linux64 only when cargo-zigbuild is missing.
pub fn cargo_build(root: &Path, package: &str) -> Result<(), String> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    println!("fmu-build: {} build --release -p {package}", Path::new(&cargo).display());
    let status = Command::new(&cargo)
        .args(["build", "--release", "-p", package])
        .current_dir(root)
        .status()
        .map_err(|e| format!("cannot run {}: {e}", Path::new(&cargo).display()))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("cargo build --release -p {package} failed ({status})"))
    }
}

fn read_text(path: &Path) -> Result<String, String> {
    std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))
}

/// The model documentation sections (Markdown), warning when there are none.
fn doc_sections(root: &Path) -> Result<Vec<Document>, String> {
    let files = model_doc_files(root);
    if files.is_empty() {
        eprintln!("fmu-build: warning: no docs/model.md; the documentation has only the variable table");
    }
    files.iter().map(|f| Document::read(f)).collect()
}

/// A preset file's text, the folder its documents are relative to, and its name in
/// messages.
pub struct PresetText<'a> {
    pub text: &'a str,
    pub dir: &'a Path,
    pub source: &'a str,
}

impl<'a> PresetText<'a> {
    /// The preset file `path` whose text is `text` and whose name in messages is `source`.
    pub fn of(path: &'a Path, text: &'a str, source: &'a str) -> Self {
        PresetText { text, dir: path.parent().unwrap_or(Path::new(".")), source }
    }
}

/// Packages the preset `p` with these `extra/` files (the reference results of a default
/// build, or none); prints and returns what was written.
pub fn package_preset(
    p: &PresetText,
    binaries: &BTreeMap<String, Vec<u8>>,
    out: &Path,
    sections: &[Document],
    extra: BTreeMap<String, Vec<u8>>,
) -> Result<String, String> {
    let PresetText { text, dir, source } = *p;
    // The model documentation, then the design point's own documents (its sizing).
    let parsed = aerobot_variables::parse_preset(text).map_err(|e| format!("{source}: {e}"))?;
    // The site's environment as the FMU builds it at initialization (either source: with
    // `environment = inputs` it is the clock of local_solar_time), so a bad string such as
    // start_utc fails here, naming it, not in a partner's master.
    environment_physics::Environment::new(&parsed.values.params.site)
        .map_err(|e| format!("{source}: {e}"))?;
    let mut sections = sections.to_vec();
    for doc in &parsed.documentation {
        let markdown =
            read_text(&dir.join(doc)).map_err(|e| format!("{doc} (documentation of {source}): {e}"))?;
        let file = Path::new(doc).file_name().and_then(|n| n.to_str()).unwrap_or(doc);
        sections.push(Document::new(file, &markdown));
    }
    let mut c = contents(text, binaries.clone(), &sections).map_err(|e| format!("{source}: {e}"))?;
    let table = crate::bake::shape_table(text).map_err(|e| format!("{source}: {e}"))?;
    c.resources.insert(crate::bake::SHAPE_TABLE_FILE.to_string(), table);
    c.extra = extra;
    write_fmu_reporting(&c, out, source)
}

/// Runs fmu-build with these arguments.
pub fn run(args: &[String]) -> Result<(), String> {
    let o = parse_args(args)?;
    if o.help {
        print!("{USAGE}");
        return Ok(());
    }
    let root = repository_root();
    if o.print_preset {
        let preset = match &o.preset {
            Some(p) => aerobot_variables::parse_preset(&read_text(p)?)
                .map_err(|e| format!("{}: {e}", p.display()))?,
            None => aerobot_variables::Preset {
                name: "Nevada prototype".into(),
                description: "The model defaults (aerobot_physics::Params::nevada(), Inputs::default())"
                    .into(),
                default_experiment: None,
                documentation: Vec::new(),
                values: Default::default(),
            },
        };
        print!("{}", preset.to_toml()?);
        return Ok(());
    }
    let target = target_dir(&root);
    let binaries = match &o.lib {
        Some(lib) => {
            let folder = platform()?;
            let bytes = read_library(lib)?;
            if folder == LINUX64.folder {
                glibc_baseline(&bytes, lib, o.all_platforms)?;
            }
            BTreeMap::from([(folder.to_string(), bytes)])
        }
        None => build_platforms(&root, &target, &o, PACKAGE, CRATE_NAME)?,
    };
    let sections = doc_sections(&root)?;
    let package = |text: &str, dir: &Path, source: &str, out: &Path| {
        let preset = PresetText { text, dir, source };
        package_preset(&preset, &binaries, out, &sections, BTreeMap::new()).map(|_| ())
    };
    match &o.preset {
        Some(preset) if o.out.as_deref().is_some_and(crate::system::is_system_dir) => {
            if o.lib.is_some() {
                return Err("--out DIR builds the environment and controller too: not with --lib".into());
            }
            let dir = o.out.as_deref().unwrap_or(&target);
            crate::system::write(&root, preset, dir, &package, |package, crate_name| {
                build_platforms(&root, &target, &o, package, crate_name)
            })?;
        }
        Some(preset) => {
            let out = match &o.out {
                Some(out) => out.clone(),
                None => {
                    let stem = preset.file_stem().and_then(|s| s.to_str()).unwrap_or("custom");
                    target.join("fmu").join(format!("aerobot-{stem}.fmu"))
                }
            };
            let (text, source) = (read_text(preset)?, preset.display().to_string());
            package_preset(
                &PresetText::of(preset, &text, &source),
                &binaries,
                &out,
                &sections,
                BTreeMap::new(),
            )?;
        }
        None => {
            for (preset, file) in DEFAULT_BUILDS {
                let extra = crate::reference::extra_files(&root, file.trim_end_matches(".fmu"))?;
                let path = root.join(preset);
                let (text, source) = (read_text(&path)?, path.display().to_string());
                let out = target.join("fmu").join(file);
                package_preset(&PresetText::of(&path, &text, &source), &binaries, &out, &sections, extra)?;
            }
            // The environment FMUs, the controller FMU, then the SSP systems of the FMUs
            // in <target>/fmu, when the libraries are built here (not with --lib).
            if o.lib.is_none() {
                let env = build_platforms(&root, &target, &o, environment::PACKAGE, environment::CRATE_NAME)?;
                environment::package_all(&root, &target, &env)?;
                crate::controller::build(&root, &target, |package, crate_name| {
                    build_platforms(&root, &target, &o, package, crate_name)
                })?;
                crate::ssp::write_default_systems(&root, &target, &package)?;
            }
        }
    }
    Ok(())
}

fn read_library(path: &Path) -> Result<Vec<u8>, String> {
    std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))
}

/// The glibc check of a linux64 library not built by the baseline toolchain (a host build,
/// or one given with --lib): a warning, or an error with --all-platforms.
fn glibc_baseline(bytes: &[u8], path: &Path, strict: bool) -> Result<(), String> {
    match crate::platform::check_glibc(bytes, GLIBC_BASELINE) {
        Ok(()) => Ok(()),
        Err(e) if strict => Err(format!("{}: {e}", path.display())),
        Err(e) => {
            eprintln!("fmu-build: warning: {}: {e}", path.display());
            Ok(())
        }
    }
}

/// The cdylib for every platform in [`PLATFORMS`], built (or, with --skip-cargo, already
/// built) by that platform's toolchain and checked. A missing toolchain leaves its
/// platform out with a warning, or is an error with --all-platforms; linux64 then falls
/// back to the host build so that the FMUs still run here.
fn build_platforms(
    root: &Path,
    target: &Path,
    o: &Options,
    package: &str,
    crate_name: &str,
) -> Result<BTreeMap<String, Vec<u8>>, String> {
    let mut binaries = BTreeMap::new();
    for p in PLATFORMS {
        let built = if o.skip_cargo {
            let path = p.built_library(target, crate_name);
            if path.is_file() {
                Ok(path)
            } else {
                Err(BuildError::Missing(format!(
                    "{}: {} is not built (--skip-cargo)",
                    p.folder,
                    path.display()
                )))
            }
        } else {
            crate::platform::build(root, target, p, package, crate_name)
        };
        match built {
            Ok(path) => {
                let bytes = read_library(&path)?;
                if p == LINUX64 {
                    // Built against the baseline: a newer symbol version is a build error.
                    crate::platform::check_glibc(&bytes, GLIBC_BASELINE)
                        .map_err(|e| format!("{}: {e}", path.display()))?;
                }
                binaries.insert(p.folder.to_string(), bytes);
            }
            Err(BuildError::Failed(e)) => return Err(e),
            Err(BuildError::Missing(e)) if o.all_platforms => {
                return Err(format!("{e} (--all-platforms requires every platform)"))
            }
            Err(BuildError::Missing(e)) => {
                eprintln!(
                    "fmu-build: warning: {e}; the FMUs are written without a {} binary built by \
                     its baseline toolchain",
                    p.folder
                );
                if p == LINUX64 && platform()? == LINUX64.folder {
                    if !o.skip_cargo {
                        cargo_build(root, package)?;
                    }
                    let path = target.join("release").join(LINUX64.cargo_file_name(crate_name));
                    let bytes = read_library(&path)?;
                    glibc_baseline(&bytes, &path, false)?;
                    eprintln!("fmu-build: warning: linux64: packaging the host build {}", path.display());
                    binaries.insert(p.folder.to_string(), bytes);
                }
            }
        }
    }
    Ok(binaries)
}
