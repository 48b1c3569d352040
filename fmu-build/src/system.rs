//! A design point's whole system: `fmu-build --preset my.toml --out DIR` writes, named
//! after the preset file, `DIR/my.fmu` (the aerobot), `DIR/my-environment.fmu` (its site:
//! the same `planet::Site` value, its release point as the position), `DIR/my-controller.fmu`
//! and the systems `DIR/my-hold.ssp`, `DIR/my-closed-loop.ssp` (with `DIR/my-coupled.fmu`)
//! bound to the preset's values (docs/system.md, "A partner's design point").

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use aerobot_physics::{Planet, Site};
use aerobot_variables::Preset;
use environment_variables::{EnvValues, Position};
use model_description::Value;

use crate::package::write_fmu_reporting;
use crate::ssp::{leak, write_systems, Flight, PackageAerobot, FLIGHTS};

/// Whether `--out` names a system's directory rather than one FMU file: an existing
/// directory, or a path that does not end in `.fmu`.
pub fn is_system_dir(out: &Path) -> bool {
    out.is_dir() || out.extension().and_then(|e| e.to_str()) != Some("fmu")
}

/// The environment of an aerobot preset: the aerobot's site as the environment's
/// parameters (one struct, not a copy of fields), its release point as the position, and
/// the preset's name and description. The site's `lon0` is the position's `lon`: the
/// environment FMU has no `lon0` variable and keeps its own reference (0).
pub fn environment_preset(p: &Preset) -> environment_variables::Preset {
    let a = &p.values.params;
    let lon0 = environment_variables::nevada().values.params.lon0;
    environment_variables::Preset {
        name: p.name.clone(),
        description: p.description.clone(),
        values: EnvValues {
            params: Site { lon0, ..a.site.clone() },
            inputs: Position { z: a.z0, lat: a.lat0, lon: a.site.lon0 },
            outputs: Default::default(),
        },
    }
}

/// `p` as the preset file the environment FMU loads (every settable variable by name),
/// read back by the FMU's own parser, which checks every value as the FMU does (the
/// setters, `start_utc` included, then the environment's ranges) and must give `p` to the
/// bit.
pub fn environment_preset_text(p: &environment_variables::Preset, source: &str) -> Result<String, String> {
    let mut values = toml::Table::new();
    for e in environment_variables::table().iter().filter(|e| e.settable()) {
        let v = match e.get(&p.values) {
            Value::Real(x) => toml::Value::Float(x),
            Value::Integer(i) => toml::Value::Integer(i.into()),
            Value::Boolean(b) => toml::Value::Boolean(b),
            Value::String(s) => toml::Value::String(s),
        };
        values.insert(e.name.to_string(), v);
    }
    let base = if p.values.params.planet == Planet::Venus { "venus" } else { "nevada" };
    let head: toml::Table = [("name", &p.name), ("description", &p.description), ("base", &base.to_string())]
        .into_iter()
        .map(|(k, v)| (k.to_string(), toml::Value::String(v.clone())))
        .collect();
    let file: toml::Table =
        [("preset".to_string(), head.into()), ("values".to_string(), values.into())].into_iter().collect();
    let text = format!(
        "# The environment of {source} (its site and release point), written by fmu-build.\n\n{}",
        toml::to_string(&file).map_err(|e| format!("{source}: the environment preset: {e}"))?
    );
    let back = environment_variables::parse_preset(&text).map_err(|e| format!("{source}: {e}"))?;
    if back != *p {
        return Err(format!("{source}: the environment preset does not read back as written"));
    }
    Ok(text)
}

/// The file names of a design point's system, after its preset's file stem.
pub struct Files {
    pub stem: String,
}

impl Files {
    pub fn aerobot(&self) -> String {
        format!("{}.fmu", self.stem)
    }
    pub fn environment(&self) -> String {
        format!("{}-environment.fmu", self.stem)
    }
    pub fn controller(&self) -> String {
        format!("{}-controller.fmu", self.stem)
    }
}

/// The flight of a design point: the default flight of its planet (target, deadband, lead,
/// release, length) with its target as high above the preset's ground as the default's is
/// above its own.
pub fn flight(files: &Files, preset: &Path, p: &aerobot_physics::Params) -> Flight {
    let (template, site) = match p.site.planet {
        Planet::Venus => (&FLIGHTS[1], Site::venus()),
        _ => (&FLIGHTS[0], Site::nevada()),
    };
    Flight {
        name: leak(files.stem.clone()),
        preset: leak(preset.display().to_string()),
        aerobot_fmu: leak(files.aerobot()),
        environment_fmu: leak(files.environment()),
        controller_fmu: leak(files.controller()),
        z_target: template.z_target + (p.site.z_ground - site.z_ground),
        ..*template
    }
}

/// Writes the system of the preset file `preset` into `dir` with the aerobot's
/// libraries packaged by `package`, the environment's and the controller's built by
/// `build_platforms(package, crate name)`. Every preset value is checked (by the
/// aerobot's and the environment's own parsers and setters) before a file is written.
pub fn write(
    root: &Path,
    preset: &Path,
    dir: &Path,
    package: &PackageAerobot,
    build_platforms: impl Fn(&str, &str) -> Result<BTreeMap<String, Vec<u8>>, String>,
) -> Result<Vec<PathBuf>, String> {
    let source = preset.display().to_string();
    let text = std::fs::read_to_string(preset).map_err(|e| format!("{source}: {e}"))?;
    let parsed = aerobot_variables::parse_preset(&text).map_err(|e| format!("{source}: {e}"))?;
    let env_text = environment_preset_text(&environment_preset(&parsed), &source)?;
    let stem = preset.file_stem().and_then(|s| s.to_str()).unwrap_or("custom").to_string();
    let files = Files { stem };
    let absolute = std::fs::canonicalize(preset).map_err(|e| format!("{source}: {e}"))?;
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;

    let docs = absolute.parent().unwrap_or(root);
    let mut written = vec![dir.join(files.aerobot())];
    package(&text, docs, &source, &written[0])?;

    let env = build_platforms(crate::environment::PACKAGE, crate::environment::CRATE_NAME)?;
    let c = crate::environment::contents(Some(&env_text), env, &crate::environment::doc_sections(root)?)?;
    written.push(dir.join(files.environment()));
    write_fmu_reporting(&c, &written[1], &format!("{source} (its site)"))?;

    let controller = build_platforms(crate::controller::PACKAGE, crate::controller::CRATE_NAME)?;
    let c = crate::controller::contents(Some(&parsed), controller, &crate::controller::doc_sections(root)?);
    written.push(dir.join(files.controller()));
    write_fmu_reporting(&c, &written[2], &format!("{source} (its aerobot's ratings)"))?;

    let flight = flight(&files, &absolute, &parsed.values.params);
    written.extend(write_systems(root, dir, dir, dir, &flight, package)?);
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_fmu_path_is_one_fmu_and_anything_else_a_system() {
        assert!(!is_system_dir(Path::new("out/my.fmu")));
        assert!(is_system_dir(Path::new("out/my-design")));
        assert!(is_system_dir(&std::env::temp_dir()));
    }

    #[test]
    fn the_environment_is_the_presets_site_and_release_point() {
        let text = testkit::preset_text("venus");
        let p = aerobot_variables::parse_preset(&text).unwrap();
        let env = environment_preset(&p);
        assert_eq!(env.values.params, Site { lon0: 0.0, ..p.values.params.site.clone() });
        assert_eq!((env.values.inputs.z, env.values.inputs.lat), (p.values.params.z0, p.values.params.lat0));
        let back = environment_variables::parse_preset(&environment_preset_text(&env, "venus").unwrap());
        assert_eq!(back.unwrap(), env);
        let mut bad = env.clone();
        bad.values.params.start_utc = "yesterday".into();
        let e = environment_preset_text(&bad, "bad.toml").unwrap_err();
        assert!(e.contains("bad.toml") && e.contains("start_utc") && e.contains("yesterday"), "{e}");
    }
}
