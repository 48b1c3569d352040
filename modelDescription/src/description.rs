//! The [`ModelDescription`] of one model and its parts besides the variables: enumeration
//! types, the default experiment, log categories, and the deterministic GUID.

use crate::{Feedthrough, Unit, Variable};

/// The `author` of every FMU of this repository.
pub const AUTHOR: &str = "aerobot FMU project";
/// What `generationTool` says; the version is the workspace's.
pub const GENERATION_TOOL: &str = concat!("aerobot fmu-build ", env!("CARGO_PKG_VERSION"));

/// An item of an enumeration type.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnumItem {
    pub name: &'static str,
    pub value: i32,
    pub description: &'static str,
}

/// An enumeration type definition.
#[derive(Clone, Debug, PartialEq)]
pub struct EnumerationType {
    pub name: &'static str,
    pub items: Vec<EnumItem>,
}

impl EnumerationType {
    /// The type `name` with its items as (name, value, description).
    pub fn new(name: &'static str, items: &[(&'static str, i32, &'static str)]) -> Self {
        let items =
            items.iter().map(|&(name, value, description)| EnumItem { name, value, description }).collect();
        Self { name, items }
    }
}

/// The `DefaultExperiment` element.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DefaultExperiment {
    pub start_time: f64,
    pub stop_time: f64,
    pub tolerance: f64,
    pub step_size: f64,
}

/// A log category (`LogCategories`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LogCategory {
    pub name: &'static str,
    pub description: &'static str,
}

/// The log categories of the generic FMI 2.0 export layer (crate `fmi2`), which every FMU
/// of this repository has in addition to its model's own. Declared here, in the crate both
/// the layer and the XML writer see, so the XML lists exactly what the binary logs under.
pub const LAYER_LOG_CATEGORIES: &[LogCategory] = &[
    LogCategory { name: "logStatusWarning", description: "Messages with status fmi2Warning" },
    LogCategory { name: "logStatusDiscard", description: "Messages with status fmi2Discard" },
    LogCategory { name: "logStatusError", description: "Messages with status fmi2Error (always delivered)" },
    LogCategory { name: "logStatusFatal", description: "Messages with status fmi2Fatal (always delivered)" },
    LogCategory { name: "logFmiCalls", description: "Every FMI function call with its arguments" },
    LogCategory { name: "logAll", description: "All messages" },
];

/// The layer's categories followed by a model's own, without duplicates (by name).
pub fn with_layer_log_categories(model: &[LogCategory]) -> Vec<LogCategory> {
    let mut v = LAYER_LOG_CATEGORIES.to_vec();
    for c in model {
        if !v.iter().any(|x| x.name == c.name) {
            v.push(*c);
        }
    }
    v
}

/// Everything `modelDescription.xml` says about one model.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelDescription {
    pub model_name: &'static str,
    pub model_identifier: &'static str,
    pub description: String,
    pub author: &'static str,
    pub version: &'static str,
    pub generation_tool: &'static str,
    pub guid: String,
    pub default_experiment: DefaultExperiment,
    pub log_categories: Vec<LogCategory>,
    pub units: Vec<Unit>,
    pub enumerations: Vec<EnumerationType>,
    pub variables: Vec<Variable>,
    /// Which inputs each output depends on directly (`ModelStructure/Outputs`).
    pub feedthrough: Feedthrough,
}

impl ModelDescription {
    /// The model description of `variables` for the model `model_identifier` (also its
    /// name): this repository's author, version and generation tool, the units the
    /// variables use, the layer's log categories, a default experiment of `stop_time` in
    /// `step_size` steps with `tolerance`; no enumerations, no direct feedthrough, no GUID
    /// (the `with_*` methods set the rest).
    pub fn new(
        model_identifier: &'static str,
        description: impl Into<String>,
        variables: Vec<Variable>,
        (stop_time, step_size, tolerance): (f64, f64, f64),
    ) -> Self {
        // A unit outside the catalogue is refused by each table's check_table test.
        let units = crate::units_used(&variables).unwrap_or_default();
        Self {
            model_name: model_identifier,
            model_identifier,
            description: description.into(),
            author: AUTHOR,
            version: env!("CARGO_PKG_VERSION"),
            generation_tool: GENERATION_TOOL,
            guid: String::new(),
            default_experiment: DefaultExperiment { start_time: 0.0, stop_time, tolerance, step_size },
            log_categories: with_layer_log_categories(&[]),
            units,
            enumerations: Vec::new(),
            variables,
            feedthrough: Feedthrough::None,
        }
    }

    /// The layer's log categories followed by the model's own.
    pub fn with_log_categories(mut self, model: &[LogCategory]) -> Self {
        self.log_categories = with_layer_log_categories(model);
        self
    }

    pub fn with_enumerations(mut self, enumerations: Vec<EnumerationType>) -> Self {
        self.enumerations = enumerations;
        self
    }

    pub fn with_feedthrough(mut self, feedthrough: Feedthrough) -> Self {
        self.feedthrough = feedthrough;
        self
    }

    /// The description text followed by a design point's name and description (a
    /// preset's); unchanged for a design point without a name (the built-in defaults).
    /// Presentation: applied after [`Self::with_guid`] it stays out of the GUID, which a
    /// binary computes from the start values it loaded.
    pub fn with_design_point(mut self, name: &str, description: &str) -> Self {
        if !name.is_empty() {
            self.description = match description.trim() {
                "" => format!("{} -- design point: {name}", self.description),
                text => format!("{} -- design point: {name}: {text}", self.description),
            };
        }
        self
    }

    /// The GUID of everything else: the SHA-256 of the XML written with an empty GUID
    /// ([`guid_from_bytes`]), so a binary computing it from the start values it loaded and
    /// the XML agree exactly when the GUIDs match.
    pub fn with_guid(mut self) -> Self {
        self.guid = String::new();
        self.guid = guid_from_bytes(crate::xml::to_xml(&self).as_bytes());
        self
    }
}

/// A GUID in the `{8-4-4-4-12}` form, from the SHA-256 of `bytes` (the first 16 bytes of
/// the digest, with the RFC 4122 version-5-style bits set so tools accept it as a UUID).
pub fn guid_from_bytes(bytes: &[u8]) -> String {
    use sha2::{Digest, Sha256};
    let digest = Sha256::digest(bytes);
    let mut b = [0u8; 16];
    b.copy_from_slice(&digest[..16]);
    b[6] = (b[6] & 0x0f) | 0x50; // version 5 (name-based, SHA)
    b[8] = (b[8] & 0x3f) | 0x80; // RFC 4122 variant
    let h: String = b.iter().map(|x| format!("{x:02x}")).collect();
    format!("{{{}-{}-{}-{}-{}}}", &h[0..8], &h[8..12], &h[12..16], &h[16..20], &h[20..32])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_design_point_names_itself_after_the_guid() {
        let md = ModelDescription::new("m", "Model", Vec::new(), (1.0, 1.0, 1e-6)).with_guid();
        let named = md.clone().with_design_point("Partner", " Ground at 1.6 km. ");
        assert_eq!(named.description, "Model -- design point: Partner: Ground at 1.6 km.");
        assert_eq!(named.guid, md.guid);
        assert_eq!(md.clone().with_design_point("Partner", "").description, "Model -- design point: Partner");
        assert_eq!(md.clone().with_design_point("", "Unnamed").description, "Model");
    }
}
