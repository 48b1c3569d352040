//! The design-point preset format: TOML with `[preset]` (name, description, optional
//! `documentation` list and `[preset.default_experiment]`), `[params]` and `[inputs]`
//! (keys = the field names of [`Params`] and [`Inputs`], enums as lowercase strings).
//! Missing keys keep the defaults.
//!
//! This module is the format only: an unknown key or a wrong type is an error naming it.
//! The range of each value is the FMU variable table's (crate `aerobot-variables`, whose
//! `parse_preset` is this parser followed by the table's checks).

use serde::{Deserialize, Serialize};

use crate::{Inputs, ModelValues, Params};

/// A design-point preset.
#[derive(Clone, Debug, PartialEq)]
pub struct Preset {
    pub name: String,
    pub description: String,
    pub default_experiment: Option<ExperimentOverride>,
    /// Extra Markdown documents for the FMU's documentation (the sizing calculation of
    /// the design point), relative to the preset file's folder.
    pub documentation: Vec<String>,
    pub values: ModelValues,
}

/// `[preset.default_experiment]`: what the preset's FMU simulates when run alone.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentOverride {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stop_time: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub step_size: Option<f64>,
}

#[derive(Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct PresetMeta {
    #[serde(default)]
    name: String,
    #[serde(default)]
    description: String,
    default_experiment: Option<ExperimentOverride>,
    #[serde(default)]
    documentation: Vec<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PresetFile {
    #[serde(default)]
    preset: PresetMeta,
    #[serde(default, deserialize_with = "params_with_site_beside")]
    params: Params,
    #[serde(default)]
    inputs: Inputs,
}

/// The site's keys as they stand in `[params]`: beside the other parameters, not in a table
/// of their own (`Params::site`).
fn site_keys() -> Vec<String> {
    match toml::Value::try_from(crate::Site::default()) {
        Ok(toml::Value::Table(t)) => t.keys().cloned().collect(),
        _ => Vec::new(),
    }
}

/// `[params]` with the site's keys gathered into `site`, as [`Params`] holds them.
fn params_with_site_beside<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Params, D::Error> {
    let mut table = toml::Table::deserialize(d)?;
    let mut site = toml::Table::new();
    for key in site_keys() {
        if let Some(v) = table.remove(&key) {
            site.insert(key, v);
        }
    }
    if !site.is_empty() {
        table.insert("site".into(), toml::Value::Table(site));
    }
    Params::deserialize(table).map_err(serde::de::Error::custom)
}

/// [`Params`] as `[params]` writes it: the site's fields beside the others.
fn params_table(params: &Params) -> Result<toml::Table, String> {
    let mut table = toml::Table::try_from(params).map_err(|e| e.to_string())?;
    if let Some(toml::Value::Table(site)) = table.remove("site") {
        table.extend(site);
    }
    Ok(table)
}

/// What the parser's "unknown field `x`, expected ..." most likely means: a `[params]` or
/// `[inputs]` key under another table (a missing header above it), or a misspelt key (the
/// closest of the expected ones).
fn unknown_key_hint(message: &str) -> Option<String> {
    let key = message.split("unknown field `").nth(1)?.split('`').next()?;
    let mut expected: Vec<String> =
        message.split("expected").nth(1)?.split('`').skip(1).step_by(2).map(str::to_string).collect();
    if expected.iter().any(|e| e == "site") {
        expected.extend(site_keys());
    }
    let keys_of =
        |v: toml::Value| v.as_table().map(|t| t.keys().cloned().collect::<Vec<_>>()).unwrap_or_default();
    for (table, keys) in [
        ("params", params_table(&Params::default()).ok()?.keys().cloned().collect()),
        ("inputs", keys_of(toml::Value::try_from(Inputs::default()).ok()?)),
    ] {
        if keys.iter().any(|k| k == key) && !expected.iter().any(|e| e == key) {
            return Some(format!("`{key}` is a [{table}] key: is the [{table}] header missing above it?"));
        }
    }
    let (best, score) =
        expected.iter().map(|e| (e, strsim::jaro_winkler(key, e))).max_by(|a, b| a.1.total_cmp(&b.1))?;
    (score > 0.85).then(|| format!("did you mean `{best}`?"))
}

impl Preset {
    /// A preset of `values` with no name, description, experiment or documents.
    pub fn of(values: ModelValues) -> Self {
        Preset {
            name: String::new(),
            description: String::new(),
            default_experiment: None,
            documentation: Vec::new(),
            values,
        }
    }

    /// Parses a preset. An unknown key, a wrong type or a default experiment that is not
    /// positive is an error naming it; the values' ranges are not checked here.
    pub fn from_toml(toml_text: &str) -> Result<Preset, String> {
        let file: PresetFile = toml::from_str(toml_text).map_err(|e| {
            let message = e.to_string();
            match unknown_key_hint(&message) {
                Some(hint) => format!("preset: {}\n{hint}", message.trim_end()),
                None => format!("preset: {}", message.trim_end()),
            }
        })?;
        if let Some(x) = file.preset.default_experiment {
            for (key, v) in [("stop_time", x.stop_time), ("step_size", x.step_size)] {
                if let Some(v) = v {
                    if !(v.is_finite() && v > 0.0) {
                        return Err(format!("preset: default_experiment.{key} = {v}: must be > 0"));
                    }
                }
            }
        }
        Ok(Preset {
            name: file.preset.name,
            description: file.preset.description,
            default_experiment: file.preset.default_experiment,
            documentation: file.preset.documentation,
            values: ModelValues { params: file.params, inputs: file.inputs, ..Default::default() },
        })
    }

    /// The complete preset file: every parameter and input spelled out, so a partner team
    /// can start its own design point from it (`fmu-build --print-preset`). Parses back to
    /// the same preset.
    pub fn to_toml(&self) -> Result<String, String> {
        #[derive(Serialize)]
        struct Meta<'a> {
            name: &'a str,
            description: &'a str,
            #[serde(skip_serializing_if = "Option::is_none")]
            default_experiment: Option<ExperimentOverride>,
            #[serde(skip_serializing_if = "<[String]>::is_empty")]
            documentation: &'a [String],
        }
        #[derive(Serialize)]
        struct File<'a> {
            preset: Meta<'a>,
            params: toml::Table,
            inputs: &'a Inputs,
        }
        let file = File {
            preset: Meta {
                name: &self.name,
                description: &self.description,
                default_experiment: self.default_experiment,
                documentation: &self.documentation,
            },
            params: params_table(&self.values.params)
                .map_err(|e| format!("preset: cannot write TOML: {e}"))?,
            inputs: &self.values.inputs,
        };
        toml::to_string(&file).map_err(|e| format!("preset: cannot write TOML: {e}"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_unknown_key_says_what_was_meant() {
        // A [params] key below another table: the header is missing.
        let e =
            Preset::from_toml("[preset.default_experiment]\nstop_time = 10.0\nalpha_zp = 0.1\n").unwrap_err();
        assert!(e.contains("`alpha_zp` is a [params] key") && e.contains("header missing"), "{e}");
        // A misspelt key: the closest known one (a site key too).
        for (text, meant) in [
            ("[params]\nalpha_zpp = 0.1\n", "alpha_zp"),
            ("[params]\nz_groud = 1300.0\n", "z_ground"),
            ("[inputs]\npump_cmdd = 1.0\n", "pump_cmd"),
        ] {
            let e = Preset::from_toml(text).unwrap_err();
            assert!(e.contains(&format!("did you mean `{meant}`?")), "{e}");
        }
        // Nothing close: no guess.
        let e = Preset::from_toml("[params]\nqqqqqq = 1.0\n").unwrap_err();
        assert!(!e.contains("did you mean") && !e.contains("header missing"), "{e}");
        // A site key of the wrong type is named.
        let e = Preset::from_toml("[params]\nz_ground = \"high\"\n").unwrap_err();
        assert!(e.contains("z_ground") && e.contains("high"), "{e}");
    }

    #[test]
    fn the_site_stands_beside_the_other_parameters() {
        let p =
            Preset::from_toml("[params]\nz_ground = 1600.0\nplanet = \"venus\"\nalpha_zp = 0.1\n").unwrap();
        let params = &p.values.params;
        assert_eq!(
            (params.site.z_ground, params.site.planet, params.alpha_zp),
            (1600.0, crate::Planet::Venus, 0.1)
        );
        let text = p.to_toml().unwrap();
        assert!(text.contains("\nz_ground = 1600.0\n") && !text.contains("site"), "{text}");
        assert_eq!(Preset::from_toml(&text).unwrap().values, p.values);
    }
}
