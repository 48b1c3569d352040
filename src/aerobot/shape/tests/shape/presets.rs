//! The shape crate's preset designs are the presets' own (presets/*.toml): "Venus" in the
//! shape tests and examples is the FMU's design point.
use aerobot_shape::ShapeDesign;

/// The shape design of a preset file's `[params]`.
fn preset_design(name: &str) -> ShapeDesign {
    let path = testkit::preset_path(name).display().to_string();
    let text = testkit::preset_text(name);
    let doc: toml::Table = text.parse().unwrap_or_else(|e| panic!("{path}: {e}"));
    let params = doc["params"].as_table().expect("a [params] table");
    let get = |key: &str| {
        let v = params.get(key).unwrap_or_else(|| panic!("{path}: no {key}"));
        v.as_float().or_else(|| v.as_integer().map(|i| i as f64)).unwrap_or_else(|| panic!("{path}: {key}"))
    };
    ShapeDesign {
        r_sp: get("r_sp"),
        r_zp_top: get("r_zp_top"),
        r_zp_bottom: get("r_zp_bottom"),
        cone_half_angle: get("cone_half_angle"),
        areal_density_zp: get("areal_density_zp"),
        areal_density_sp: get("areal_density_sp"),
        m_payload: get("m_payload"),
        m_fittings: get("m_fittings"),
    }
}

#[test]
fn the_preset_designs_are_the_presets() {
    assert_eq!(ShapeDesign::nevada(), preset_design("nevada"));
    assert_eq!(ShapeDesign::venus(), preset_design("venus"));
}
