//! The design range (docs/model-shape.md, "Design range"): runs that vary payload,
//! fittings, free lift, launch altitude or optics inside their planet's design range share
//! one shape table; a run outside it gets a table for its own range.

use aerobot_physics::design_range::{shape_range, DesignRange};
use aerobot_physics::shape::{LoadGroups, Regime, ShapeLoad, ShapeModel};
use aerobot_physics::simulation::{shape_table_for, Simulation};
use aerobot_physics::Params;

use crate::preset;

fn variants(p: &Params) -> Vec<Params> {
    let d = DesignRange::of(p.site.planet);
    let mid = |s: [f64; 2], f: f64| s[0] + f * (s[1] - s[0]);
    vec![
        Params { m_payload: mid(d.m_payload, 0.9), ..p.clone() },
        Params { m_fittings: mid(d.m_fittings, 0.1), ..p.clone() },
        Params { free_lift0: mid(d.free_lift0, 0.7), ..p.clone() },
        Params {
            z0: mid(d.z0, 0.2),
            site: aerobot_physics::Site { z_ground: p.site.z_ground.min(mid(d.z0, 0.2)), ..p.site.clone() },
            ..p.clone()
        },
        Params { alpha_zp: p.alpha_zp * 1.5, eps_zp: p.eps_zp * 0.8, ..p.clone() },
    ]
}

#[test]
fn runs_inside_the_design_range_share_one_table() {
    for name in ["nevada", "venus"] {
        let (p, i) = preset(name);
        let (_, range) = shape_table_for(&p, &i).unwrap();
        let atm = aerobot_physics::atmosphere::Atmosphere::built_in(p.site.planet, p.site.t_offset);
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
        let d = DesignRange::of(p.site.planet);
        let mut runs = 0;
        for z0 in [d.z0[0], 0.5 * (d.z0[0] + d.z0[1]), d.z0[1]] {
            for m_payload in d.m_payload {
                for m_fittings in d.m_fittings {
                    for free_lift0 in d.free_lift0 {
                        for dp_sp0 in d.dp_sp0 {
                            let q = Params {
                                z0,
                                site: aerobot_physics::Site {
                                    z_ground: p.site.z_ground.min(z0),
                                    ..p.site.clone()
                                },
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
    let q = Params {
        m_payload: 1.3 * DesignRange::of(p.site.planet).m_payload[1],
        z0: 0.0,
        site: aerobot_physics::Site { z_ground: 0.0, ..p.site.clone() },
        ..p
    };
    let (_, r) = shape_table_for(&q, &i).unwrap();
    assert!(r != range && !range.covers(&r), "{r:?} inside {range:?}");
    Simulation::new(&q, &i, 0.0).unwrap();
}

/// Loads with rho_zp_gas = ratio rho_atm on a 40 x 40 grid of rho_atm and m_sp_gas that the
/// model's range covers.
fn grid_loads(m: &ShapeModel, rho_atm: [f64; 2], ratio: f64, m_sp_gas: [f64; 2], g: f64) -> Vec<ShapeLoad> {
    let mut l = Vec::new();
    for i in 0..40 {
        for j in 0..40 {
            let ra = rho_atm[0] + (rho_atm[1] - rho_atm[0]) * i as f64 / 39.0;
            let ms = m_sp_gas[0] + (m_sp_gas[1] - m_sp_gas[0]) * j as f64 / 39.0;
            let load = ShapeLoad { v_total: 1.0, rho_atm: ra, rho_zp_gas: ratio * ra, m_sp_gas: ms, g };
            if m.v_min(&load).is_ok() {
                l.push(load);
            }
        }
    }
    l
}

/// The transition (docs/model-shape.md "Transition"), on the presets' design-range tables:
/// where the paper's family folds at or below the necked family's top v_nt, the band from
/// v_nt to the floor is the transition (unflagged) and both its claims hold against direct
/// solves: the paper's BVP has a slack shape at every fill of the band (9 per load), and
/// the necked family reaches v_nt. Prints how far the bridge lies from the slack shapes
/// (at most the snap between the two shapes at v_nt, also printed).
#[test]
fn the_transition_band_has_a_slack_shape_at_every_fill_and_a_necked_one_at_its_bottom() {
    // (name, rho_atm and m_sp_gas spans of the grid, helium/air density ratio, g)
    let cases =
        [("venus", [0.3, 1.5], 0.092, [3.0, 20.0], 8.87), ("nevada", [0.7, 2.2], 0.138, [0.3, 3.5], 9.81)];
    for (name, rho_atm, ratio, m_sp, g) in cases {
        let (p, i) = preset(name);
        let sim = Simulation::new(&p, &i, 0.0).unwrap();
        let m = sim.shape();
        let d = m.design();
        let bvp = m.bvp();
        let (mut n, mut worst_a, mut worst_node, mut snap) = (0, 0.0f64, 0.0f64, 0.0f64);
        for l0 in grid_loads(m, rho_atm, ratio, m_sp, g) {
            let v_floor = m.v_min(&l0).unwrap();
            let [_, v_nt] = m.necked_range(&l0).unwrap().unwrap();
            let at = |v: f64| m.eval(&ShapeLoad { v_total: v, ..l0 }).unwrap();
            if at(0.5 * (v_floor + v_nt)).regime != Regime::Transition {
                continue;
            }
            n += 1;
            let lg = LoadGroups::new(d, &l0).unwrap();
            for k in 1..10 {
                let v = v_nt + (v_floor - v_nt) * k as f64 / 10.0;
                let o = at(v);
                assert_eq!(o.regime, Regime::Transition, "{name} {l0:?} V {v}");
                let s = bvp.solve_volume(lg, v).unwrap_or_else(|e| panic!("{name} {l0:?} V {v}: {e}"));
                worst_a = worst_a.max((o.a_top - s.output.a_top).abs());
                for j in 0..4 {
                    worst_node = worst_node.max((o.node_area[j] - s.output.node_area[j]).abs());
                }
            }
            let top =
                bvp.necked_path(lg, v_nt, 0.9 * v_nt).map(|p| p.iter().map(|q| q.volume).fold(0.0, f64::max));
            assert!(
                top.is_some_and(|v| v >= v_nt * (1.0 - 1e-6)),
                "{name} {l0:?}: necked top {top:?} < {v_nt}"
            );
            let slack = bvp.solve_volume(lg, v_nt).unwrap_or_else(|e| panic!("{name} {l0:?} V {v_nt}: {e}"));
            snap = snap.max((at(v_nt).a_top - slack.output.a_top).abs());
        }
        println!(
            "{name}: {n} loads with a transition band; bridge against the slack shapes: A_top within \
             {worst_a:.3} m2, node areas within {worst_node:.3} m2; the snap at v_nt (A_top) {snap:.3} m2"
        );
        // (Nevada's design range meets it only at densities above 2 kg/m3, if at all)
        assert!(n > 100 || name == "nevada", "{name}: only {n} transition loads met");
    }
}
