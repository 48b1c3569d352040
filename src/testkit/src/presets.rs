//! The repository's presets, found from this crate's manifest directory.

use std::fmt::Display;
use std::path::{Path, PathBuf};

/// The repository's root directory (this crate lives in `src/testkit`).
pub fn repo_root() -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).ancestors().nth(2);
    root.expect("src/testkit has a grandparent").to_path_buf()
}

/// `presets/<name>.toml` of the repository.
pub fn preset_path(name: &str) -> PathBuf {
    repo_root().join("presets").join(format!("{name}.toml"))
}

/// The text of `presets/<name>.toml`; panics naming the file if it cannot be read.
pub fn preset_text(name: &str) -> String {
    let path = preset_path(name);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()))
}

/// `presets/<name>.toml` parsed by `parse` (e.g. `aerobot_physics::preset::Preset::from_toml`);
/// panics naming the file if it cannot be read or parsed.
pub fn preset<T, E: Display>(name: &str, parse: impl FnOnce(&str) -> Result<T, E>) -> T {
    parse(&preset_text(name)).unwrap_or_else(|e| panic!("presets/{name}.toml: {e}"))
}
