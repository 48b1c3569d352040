//! The design range (docs/model-shape.md, "Design range"): runs that vary payload,
//! fittings, free lift, launch altitude or optics inside their planet's design range share
//! one shape table; a run outside it gets a table for its own range.

use aerobot_model::design_range::{shape_range, DesignRange};
use aerobot_model::simulation::{shape_table_for, Simulation};
use aerobot_model::{Inputs, Params};

fn preset(name: &str) -> (Params, Inputs) {
    let path = format!("{}/../../presets/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("cannot read {path}: {e}"));
    let v = aerobot_model::preset::Preset::from_toml(&text).unwrap_or_else(|e| panic!("{path}: {e}")).values;
    (v.params, v.inputs)
}

fn variants(p: &Params) -> Vec<Params> {
    let d = DesignRange::of(p.planet);
    let mid = |s: [f64; 2], f: f64| s[0] + f * (s[1] - s[0]);
    vec![
        Params { m_payload: mid(d.m_payload, 0.9), ..p.clone() },
        Params { m_fittings: mid(d.m_fittings, 0.1), ..p.clone() },
        Params { free_lift0: mid(d.free_lift0, 0.7), ..p.clone() },
        Params { z0: mid(d.z0, 0.2), z_ground: p.z_ground.min(mid(d.z0, 0.2)), ..p.clone() },
        Params { alpha_zp: p.alpha_zp * 1.5, eps_zp: p.eps_zp * 0.8, ..p.clone() },
    ]
}

#[test]
fn runs_inside_the_design_range_share_one_table() {
    for name in ["nevada", "venus"] {
        let (p, i) = preset(name);
        let (_, range) = shape_table_for(&p, &i).unwrap();
        let atm = aerobot_model::atmosphere::Atmosphere::built_in(p.planet, p.t_offset);
        assert_eq!(
            Some(&range),
            shape_range(&p, &atm).as_ref(),
            "{name}: the preset runs on the design range"
        );
        println!("{name} design range {range:?}");
        let base = Simulation::new(&p, &i, 0.0).unwrap();
        for q in variants(&p) {
            let (_, r) = shape_table_for(&q, &i).unwrap();
            assert_eq!(r, range, "{name}: {q:?}");
            let s = Simulation::new(&q, &i, 0.0).unwrap_or_else(|e| panic!("{name} {q:?}: {e}"));
            assert!(s.shape().shares_table_with(base.shape()), "{name}: {q:?} built its own table");
        }
    }
}

/// The span ends combined, at the bottom, the middle and the top of the launch altitudes,
/// each run with its own thermal initialization (the corners that build the range start at
/// the air's temperature: the margin covers the difference, docs/model-shape.md "Design
/// range").
#[test]
fn runs_at_the_design_range_corners_share_its_table() {
    for name in ["nevada", "venus"] {
        let (p, i) = preset(name);
        let (_, range) = shape_table_for(&p, &i).unwrap();
        let d = DesignRange::of(p.planet);
        let mut runs = 0;
        for z0 in [d.z0[0], 0.5 * (d.z0[0] + d.z0[1]), d.z0[1]] {
            for m_payload in d.m_payload {
                for m_fittings in d.m_fittings {
                    for free_lift0 in d.free_lift0 {
                        for dp_sp0 in d.dp_sp0 {
                            let q = Params {
                                z0,
                                z_ground: p.z_ground.min(z0),
                                m_payload,
                                m_fittings,
                                free_lift0,
                                dp_sp0,
                                ..p.clone()
                            };
                            // a corner the envelope cannot hold (a full ZP) is not a run
                            let r = match shape_table_for(&q, &i) {
                                Ok((_, r)) => r,
                                Err(e) if e.to_string().contains("the envelope holds only") => continue,
                                Err(e) => panic!("{name}: z0 {z0}, payload {m_payload}: {e}"),
                            };
                            runs += 1;
                            assert_eq!(r, range, "{name}: z0 {z0}, payload {m_payload}, fittings {m_fittings}, free lift {free_lift0}, dP_SP0 {dp_sp0}");
                        }
                    }
                }
            }
        }
        println!("{name}: {runs} corner runs on the design range");
        assert!(runs >= 32, "{name}: only {runs} of 96 corner runs initialize");
    }
}

#[test]
fn a_run_outside_the_design_range_gets_its_own_range() {
    let (p, i) = preset("nevada");
    let (_, range) = shape_table_for(&p, &i).unwrap();
    // 1.3 times the heaviest payload of the design range: its M_net is outside the table's
    let q = Params { m_payload: 1.3 * DesignRange::of(p.planet).m_payload[1], z0: 0.0, z_ground: 0.0, ..p };
    let (_, r) = shape_table_for(&q, &i).unwrap();
    assert!(r != range && !range.covers(&r), "{r:?} inside {range:?}");
    Simulation::new(&q, &i, 0.0).unwrap();
}
