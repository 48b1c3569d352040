//! The baked shape table (docs/model-shape.md, "Baked table"): `fmu-build` builds the
//! preset's shape table over its design range and ships it as
//! `resources/shape-table.bin`; the binary loads it at instantiation and uses it when an
//! instance's geometry, films and design range are the preset's.

use aerobot_physics::shape::ShapeModel;
use aerobot_physics::simulation::shape_table_for;
use aerobot_variables::parse_preset;

pub use aerobot_physics::design_range::SHAPE_TABLE_FILE;

/// The serialized shape table of the preset `preset_text`, for the range its
/// `Simulation::new` chooses (the design range): versioned and hash-checked
/// (`ShapeModel::to_bytes`). The bytes are a deterministic function of the preset, so the
/// FMU stays reproducible.
pub fn shape_table(preset_text: &str) -> Result<Vec<u8>, String> {
    let preset = parse_preset(preset_text)?;
    let v = &preset.values;
    let (design, range) = shape_table_for(&v.params, &v.inputs).map_err(|e| e.to_string())?;
    let m = ShapeModel::new(&design, &range).map_err(|e| format!("shape table: {e}"))?;
    Ok(m.to_bytes())
}
