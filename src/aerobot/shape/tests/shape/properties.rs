//! Checked properties of the shape model (docs/requirements.md section 3, "Shape"; docs/model-shape.md).
use aerobot_shape::*;
use std::f64::consts::PI;

fn nevada_range(d: &ShapeDesign) -> ShapeRange {
    ShapeRange::for_flight(d, [0.85, 1.15], [0.13, 0.15], [0.5, 3.0], None)
}

fn load(v: f64, rho_atm: f64, m_sp_gas: f64) -> ShapeLoad {
    ShapeLoad { v_total: v, rho_atm, rho_zp_gas: 0.14 * rho_atm, m_sp_gas, g: 9.79 }
}

fn venus_design() -> ShapeDesign {
    ShapeDesign {
        r_sp: 3.75,
        r_zp_top: 7.5,
        r_zp_bottom: 3.75,
        m_payload: 100.0,
        m_fittings: 30.0,
        areal_density_zp: 0.15,
        areal_density_sp: 0.5,
        ..ShapeDesign::nevada()
    }
}

#[test]
fn full_inflation_is_the_inflated_geometry() {
    let d = ShapeDesign::nevada();
    let m = ShapeModel::with_grid(&d, &nevada_range(&d), [2, 2, 9]).unwrap();
    assert!((m.v_max() - 72.61).abs() < 0.005);
    let o = m.eval(&load(m.v_max(), 1.0, 1.0)).unwrap();
    assert_eq!(o.regime, Regime::Full);
    assert!((o.a_top - PI * 2.5 * 2.5).abs() < 1e-12 && (o.a_top - 19.63).abs() < 0.005);
    assert!((o.a_side - 22.85).abs() < 0.005, "A_side {}", o.a_side);
    // contact ends at the inflated geometry's own tangent point
    assert!((o.beta - (90f64 - 30.0).to_radians()).abs() < 1e-12);
    let total: f64 = o.node_area.iter().sum();
    // node 1 is one contact area for both films
    assert!((total - (m.geometry().area() + 4.0 * PI * 1.25 * 1.25 - o.node_area[0])).abs() < 1e-9);
    // the table is continuous into full inflation
    let just_below = m.eval(&load(m.v_max() - 1e-9, 1.0, 1.0)).unwrap();
    assert_ne!(just_below.regime, Regime::Full);
    assert!((just_below.a_side - o.a_side).abs() < 1e-3 && (just_below.a_top - o.a_top).abs() < 1e-6);
}

#[test]
fn base_buoyancy_is_the_full_sphere_at_beta_pi() {
    let (r, rho, g) = (1.25, 0.9, 9.8);
    for z_p in [-1.0, 0.0, 2.0, 5.0] {
        let f = f_buoy(PI, z_p, r, rho, g);
        assert!((f - 4.0 / 3.0 * PI * r.powi(3) * rho * g).abs() < 1e-9 * f);
    }
    // half way: the hemisphere's buoyancy plus the pressure at the centre on the equator disc
    let f = f_buoy(PI / 2.0, 2.0, r, rho, g);
    let want = PI * r * r * rho * g * (2.0 - r) + 2.0 / 3.0 * PI * r.powi(3) * rho * g;
    assert!((f - want).abs() < 1e-9 * want);
}

#[test]
fn end_conditions_hold_and_volume_is_monotonic_in_s_l() {
    let d = ShapeDesign::nevada();
    let bvp = Bvp::new(&d, BVP_STEPS).unwrap();
    let g = LoadGroups::new(&d, &load(55.0, 1.04, 1.2)).unwrap();
    let p = bvp.path(g, f64::NEG_INFINITY, 0.04 * bvp.geometry().length()).unwrap();
    assert!(p.folded, "the slack family ends at its fold");
    assert!(p.points.len() > 10);
    let s2 = bvp.geometry().s_upper_tangent();
    for w in p.points.windows(2) {
        let ((a, va), (b, vb)) = (w[0], w[1]);
        // s is measured from the bottom apex: the taut apex shrinks and V falls as s_l grows
        assert!(vb < va, "volume not monotonic: {va} -> {vb}");
        if (a.s_l <= s2) == (b.s_l <= s2) {
            assert!(b.s_l > a.s_l);
        }
    }
    for v in [72.5, 70.0, 62.0, 55.0, 50.0] {
        let s = bvp.solve_volume(g, v).unwrap();
        assert!(s.theta_err.abs() < 1e-9 && s.r_err.abs() < 1e-9, "V {v}: {} {}", s.theta_err, s.r_err);
        assert!((s.volume - v).abs() < 1e-9 * v);
        assert!(s.overshoot <= 1e-8 && s.f_tension > 0.0);
    }
    // the launch state is a peanut: film on the SP beyond its equator
    let launch = bvp.solve_volume(g, 55.0).unwrap();
    assert!(launch.output.beta > PI / 2.0, "beta {}", launch.output.beta);
    assert!(launch.output.a_top < 19.63 && launch.output.a_side < 22.85);
}

#[test]
fn table_is_continuous_in_fill_and_close_to_direct_solves() {
    let d = ShapeDesign::nevada();
    let m = ShapeModel::with_grid(&d, &nevada_range(&d), [3, 2, 25]).unwrap();
    assert!(m.stats().max_end_residual < 1e-9);
    let l = load(60.0, 1.0, 1.5);
    let v_lo = m.v_min(&l).unwrap();
    // continuity: the change over a step shrinks with the step everywhere (a jump would not)
    let n = 400;
    for i in 0..n {
        let v = v_lo + (m.v_max() - v_lo) * (i as f64 + 0.37) / n as f64;
        let at = |v: f64| m.eval(&ShapeLoad { v_total: v, ..l }).unwrap();
        let (o, big, small) = (at(v), at(v + 1e-3), at(v + 1e-6));
        let pairs = |x: &ShapeOutput| {
            [x.a_top, x.a_side, x.node_area[0], x.node_area[1], x.node_area[2], x.node_area[3]]
        };
        let (p0, p1, p2) = (pairs(&o), pairs(&big), pairs(&small));
        for k in 0..6 {
            let (d1, d2) = ((p1[k] - p0[k]).abs(), (p2[k] - p0[k]).abs());
            assert!(d2 <= 0.2 * d1 + 1e-7, "output {k} not continuous at V {v}: {d1} then {d2}");
        }
    }
    for (v, rho, msp) in [(58.3, 0.93, 0.7), (64.1, 1.07, 2.2), (69.9, 0.99, 1.1)] {
        let l = load(v, rho, msp);
        let a = m.eval(&l).unwrap();
        let b = m.solve_direct(&l).unwrap().output;
        assert!((a.a_top - b.a_top).abs() < 2e-3 * b.a_top, "A_top {} vs {}", a.a_top, b.a_top);
        assert!((a.a_side - b.a_side).abs() < 2e-3 * b.a_side, "A_side {} vs {}", a.a_side, b.a_side);
        for k in 0..4 {
            assert!((a.node_area[k] - b.node_area[k]).abs() < 5e-3 * (b.node_area[k] + 1.0), "node {k}");
        }
    }
}

#[test]
fn venus_scale_shapes() {
    let d = venus_design();
    let bvp = Bvp::new(&d, BVP_STEPS).unwrap();
    // 3x the Nevada geometry: 27x the volume
    assert!((bvp.v_max() - 27.0 * 72.608).abs() < 0.5);
    let g = LoadGroups::new(
        &d,
        &ShapeLoad { v_total: 1000.0, rho_atm: 0.6, rho_zp_gas: 0.055, m_sp_gas: 40.0, g: 8.87 },
    )
    .unwrap();
    for v in [1900.0, 1500.0, 1000.0, 700.0] {
        let s = bvp.solve_volume(g, v).unwrap();
        assert!(s.theta_err.abs() < 1e-9 && s.r_err.abs() < 1e-9);
        assert!((s.volume - v).abs() < 1e-9 * v);
        assert!(s.output.a_top <= PI * 7.5 * 7.5 + 1e-9);
    }
    let low = bvp.solve_volume(g, 700.0).unwrap();
    assert!(low.output.beta > PI / 2.0, "low fill is a peanut");
}

#[test]
fn bad_input_is_an_error() {
    let d = ShapeDesign::nevada();
    let m = ShapeModel::with_grid(&d, &nevada_range(&d), [2, 2, 9]).unwrap();
    let ok = load(60.0, 1.0, 1.0);
    assert!(m.eval(&ShapeLoad { v_total: f64::NAN, ..ok }).is_err());
    assert!(m.eval(&ShapeLoad { rho_zp_gas: 1.2, ..ok }).is_err());
    // below the BVP's floor: the necked regime, not an error
    let low = m.eval(&ShapeLoad { v_total: 20.0, ..ok }).unwrap();
    assert_eq!(low.regime, Regime::Necked);
    // the direct solver still refuses a fill below the fold, naming the volume
    let e = m.solve_direct(&ShapeLoad { v_total: 20.0, ..ok }).unwrap_err();
    assert!(matches!(e, ShapeError::BelowMinimumFill { .. }) && e.to_string().contains("20"), "{e}");
    assert!(m.eval(&ShapeLoad { v_total: -1.0, ..ok }).is_err());
    assert!(m.eval(&ShapeLoad { v_total: f64::INFINITY, ..ok }).is_err());
    let e = m.eval(&ShapeLoad { rho_atm: 0.3, rho_zp_gas: 0.04, ..ok }).unwrap_err();
    assert!(e.to_string().contains("rho_diff"), "{e}");
    assert!(ShapeModel::new(&ShapeDesign { r_zp_bottom: 1.0, ..d.clone() }, &nevada_range(&d)).is_err());
    assert!(ShapeModel::new(&ShapeDesign { m_payload: -1.0, ..d.clone() }, &nevada_range(&d)).is_err());
}

/// The right-hand side's evaluation (`ShapeFields::Thermal`) gives the fields it names
/// exactly as `eval` does, over fills from below the floor to full inflation and over the
/// load range, and NaN for the ones it skips (only where the table is interpolated).
#[test]
fn thermal_fields_are_evals_to_the_bit() {
    let d = ShapeDesign::nevada();
    let m = ShapeModel::with_grid(&d, &nevada_range(&d), [3, 3, 9]).unwrap();
    let mut interpolated = 0;
    for rho_atm in [0.86, 0.93, 1.0, 1.08, 1.14] {
        for m_sp_gas in [0.6, 1.7, 2.9] {
            let l = load(50.0, rho_atm, m_sp_gas);
            let v_lo = m.v_min(&l).unwrap();
            for k in 0..=40 {
                let v = 0.9 * v_lo + (m.v_max() + 0.5 - 0.9 * v_lo) * k as f64 / 40.0;
                let l = ShapeLoad { v_total: v, ..l };
                let (a, t) = (m.eval(&l).unwrap(), m.eval_fields(&l, ShapeFields::Thermal).unwrap());
                let same = |x: f64, y: f64| x.to_bits() == y.to_bits();
                assert!(
                    same(a.a_top, t.a_top)
                        && same(a.a_side, t.a_side)
                        && (0..NODES).all(|i| same(a.node_area[i], t.node_area[i])
                            && same(a.node_film_mass[i], t.node_film_mass[i]))
                        && same(a.beta, t.beta)
                        && same(a.s_widest, t.s_widest)
                        && same(a.r_max, t.r_max)
                        && [(a.l_zp, t.l_zp), (a.l_sp, t.l_sp), (a.l_outer, t.l_outer)]
                            .iter()
                            .all(|p| same(p.0, p.1)),
                    "V {v}, rho_atm {rho_atm}, m_SP {m_sp_gas}: {a:?} against {t:?}"
                );
                if v >= v_lo && v < m.v_max() {
                    interpolated += 1;
                    assert!(
                        t.z_p.is_nan() && t.s_l.is_nan() && t.height.is_nan() && t.regime == Regime::Slack
                    );
                } else {
                    assert_eq!(a, t, "outside the interpolant every field is computed");
                }
            }
        }
    }
    assert!(interpolated > 400, "{interpolated} states in the interpolant");
}

/// The geometry's surface areas below s (kept with the geometry, not stored) read back
/// from its serialized form, and agree with the zones they sum.
#[test]
fn inflated_areas_survive_serialization() {
    let d = ShapeDesign::nevada();
    let m = ShapeModel::with_grid(&d, &nevada_range(&d), [2, 2, 9]).unwrap();
    let g = m.geometry();
    let back: InflatedGeometry = postcard::from_bytes(&postcard::to_stdvec(g).unwrap()).unwrap();
    assert_eq!(&back, g);
    assert_eq!(back.area().to_bits(), g.area_below(g.length()).to_bits());
    // the whole area: the two sphere zones and the cone's frustum
    let (rb, rt, al) = (g.r_bottom(), g.r_top(), g.cone_half_angle());
    let cone = (g.s_upper_tangent() - g.s_lower_tangent()) * PI * (rb + rt) * al.cos();
    let want = 2.0 * PI * rb * rb * (1.0 - al.sin()) + cone + 2.0 * PI * rt * rt * (1.0 + al.sin());
    assert!((g.area() - want).abs() < 1e-12 * want, "{} against {want}", g.area());
}
