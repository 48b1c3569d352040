//! Below the BVP's floor (docs/model-shape.md "Necked regime"): the bridge and the necked
//! regime, continuity at the floor, at the necked top and in the load, the flags, film areas
//! and masses, the necked regime's interpolation error against direct solves.
use aerobot_shape::*;
use std::f64::consts::PI;

fn nevada() -> (ShapeDesign, ShapeModel) {
    let d = ShapeDesign::nevada();
    let r = ShapeRange::for_flight(&d, [0.85, 1.15], [0.13, 0.15], [0.5, 3.0], None);
    let m = ShapeModel::with_grid(&d, &r, [3, 2, 17]).unwrap();
    (d, m)
}

/// The shape crate's Venus reference design (`ShapeDesign::venus_reference`) over the 52-62 km range (docs/venus-sizing.md).
fn venus() -> (ShapeDesign, ShapeModel) {
    let d = ShapeDesign::venus_reference();
    let r = ShapeRange::for_flight(&d, [0.32, 1.34], [0.085, 0.1], [3.0, 20.0], None);
    let m = ShapeModel::with_grid(&d, &r, [5, 2, 17]).unwrap();
    (d, m)
}

/// Every real-valued field of an output.
fn fields(o: &ShapeOutput) -> [f64; 17] {
    let (a, m) = (o.node_area, o.node_film_mass);
    [
        o.a_top, o.a_side, a[0], a[1], a[2], a[3], m[0], m[1], m[2], m[3], o.beta, o.z_p, o.s_l, o.s_widest,
        o.r_max, o.height, o.l_zp,
    ]
}

/// Loads spread over the model's range, with rho_zp_gas = ratio * rho_atm.
fn loads(rho_atm: [f64; 2], ratio: f64, m_sp_gas: [f64; 2]) -> Vec<ShapeLoad> {
    let mut v = Vec::new();
    for i in 0..3 {
        for j in 0..3 {
            let ra = rho_atm[0] + (rho_atm[1] - rho_atm[0]) * (0.05 + 0.45 * i as f64);
            let ms = m_sp_gas[0] + (m_sp_gas[1] - m_sp_gas[0]) * (0.05 + 0.45 * j as f64);
            v.push(ShapeLoad { v_total: 1.0, rho_atm: ra, rho_zp_gas: ratio * ra, m_sp_gas: ms, g: 9.0 });
        }
    }
    v
}

/// Every field changes by a vanishing amount over a vanishing step at `v` (either side).
fn continuous_at(at: &dyn Fn(f64) -> ShapeOutput, v: f64, what: &str) {
    let o = at(v);
    for side in [-1.0, 1.0] {
        let (big, small) = (at(v * (1.0 + side * 1e-5)), at(v * (1.0 + side * 1e-8)));
        let (f0, f1, f2) = (fields(&o), fields(&big), fields(&small));
        for k in 0..f0.len() {
            let (d1, d2) = ((f1[k] - f0[k]).abs(), (f2[k] - f0[k]).abs());
            assert!(
                d2 <= 0.01 * d1 + 1e-12 * (1.0 + f0[k].abs()),
                "field {k} jumps at {what} V = {v} (side {side}): {d1} then {d2}"
            );
        }
        assert!((small.l_outer - o.l_outer).abs() <= 0.01 * (big.l_outer - o.l_outer).abs() + 1e-12);
        assert_eq!(small.l_sp, o.l_sp);
    }
}

/// Below the floor (docs/model-shape.md "Necked regime"): the bridge from the floor shape to
/// the necked family's top, the necked family down to its lowest volume, the lowest shape
/// held below it; value continuity at the floor and at the necked top, the flags, film
/// areas and masses: for one model over its loads.
fn check_model(d: &ShapeDesign, m: &ShapeModel, loads: &[ShapeLoad]) {
    let (v_sp, r) = (d.v_sp(), d.r_sp);
    let a_sp_disc = PI * r * r;
    let a_zp = m.geometry().area();
    let want_mass = d.areal_density_zp * a_zp + d.m_sp_film();
    for &l0 in loads {
        let v_floor = m.v_min(&l0).unwrap();
        assert!(v_floor > v_sp && v_floor < m.v_max());
        let [v_bot, v_top] = m.necked_range(&l0).unwrap().expect("a necked section");
        assert!(v_sp < v_bot && v_bot < v_top && v_top < v_floor, "{v_sp} {v_bot} {v_top} {v_floor}");
        let at = |v: f64| m.eval(&ShapeLoad { v_total: v, ..l0 }).unwrap();
        let floor = at(v_floor);
        assert_eq!(floor.regime, Regime::Slack, "the floor itself is the table's");
        // the regime switches at the floor and at the necked top
        // (the transition where the paper's family folds below the necked top, else the
        // bridge that stands in)
        let next_below = at(v_floor * (1.0 - f64::EPSILON)).regime;
        assert!(
            matches!(next_below, Regime::Transition | Regime::StandIn(StandIn::Bridge)),
            "{next_below:?}"
        );
        assert_eq!(at(v_floor * (1.0 + f64::EPSILON)).regime, Regime::Slack);
        assert_eq!(at(v_top * (1.0 - 1e-12)).regime, Regime::Necked);
        continuous_at(&at, v_floor, "the floor");
        continuous_at(&at, v_top, "the necked top");
        continuous_at(&at, 0.5 * (v_top + v_bot), "inside the necked regime");
        // below the lowest necked volume its shape is held (a stand-in)
        let lowest = at(v_bot);
        let held = at(0.5 * (v_sp + v_bot));
        assert!(held.regime == Regime::StandIn(StandIn::Necked) && lowest.regime == Regime::Necked);
        assert_eq!(held.node_area, lowest.node_area);
        assert_eq!(held.a_top, lowest.a_top);
        assert_eq!(at(0.5 * v_sp), held, "clamped below V_SP (a slack SP can take the total volume there)");
        // every state: r_max at least the SP's, nodes 1 + 2 the SP film, film masses summing to
        // both films' (the material is conserved); the necked regime has the SP wrapped
        let n = 60;
        for i in 1..=n {
            let v = v_floor - (v_floor - 0.9 * v_bot) * i as f64 / n as f64;
            let o = at(v);
            let below_floor = matches!(
                o.regime,
                Regime::Transition | Regime::Necked | Regime::StandIn(StandIn::Bridge | StandIn::Necked)
            );
            assert!(below_floor, "V {v}: {:?}", o.regime);
            assert!(o.a_top >= a_sp_disc * (1.0 - 1e-12) && o.r_max >= r * (1.0 - 1e-12));
            assert!(o.l_zp > 0.0 && o.height >= 2.0 * r - 1e-9 && o.a_side > a_sp_disc);
            assert!(o.node_area.iter().all(|&a| a >= 0.0), "{:?}", o.node_area);
            assert!((o.node_area[0] + o.node_area[1] - d.a_sp()).abs() < 1e-9 * d.a_sp());
            let mass: f64 = o.node_film_mass.iter().sum();
            assert!((mass - want_mass).abs() < 1e-9 * want_mass, "film mass {mass} vs {want_mass}");
            if o.regime.is_necked() {
                assert_eq!(o.node_area[1], 0.0);
                assert_eq!(o.beta, PI);
            }
        }
    }
}

/// The table's necked regime against direct necked solves at loads between its columns.
fn check_accuracy(d: &ShapeDesign, m: &ShapeModel, loads: &[ShapeLoad], tol_a_top: f64) {
    let bvp = m.bvp();
    let mut worst: f64 = 0.0;
    for &l0 in loads {
        let g = LoadGroups::new(d, &l0).unwrap();
        let [v_bot, v_top] = m.necked_range(&l0).unwrap().unwrap();
        let direct = bvp.necked_path(g, v_top, v_bot).expect("a direct necked family");
        for s in direct.iter().filter(|s| s.volume > v_bot && s.volume < v_top) {
            let o = m.eval(&ShapeLoad { v_total: s.volume, ..l0 }).unwrap();
            assert!(o.regime.is_necked());
            worst = worst.max((o.a_top - s.output.a_top).abs());
        }
    }
    println!("necked regime: max |A_top table - direct| {worst:.3e} m2");
    assert!(worst < tol_a_top, "A_top error {worst}");
}

/// Continuity in the load at a fixed volume while the load's floor moves across it.
fn check_load_continuity(m: &ShapeModel, l0: ShapeLoad, rho_atm: [f64; 2], ratio: f64) {
    let at = |ra: f64| m.eval(&ShapeLoad { rho_atm: ra, rho_zp_gas: ratio * ra, ..l0 }).unwrap();
    let n = 300;
    let (mut seen_below, mut seen_above) = (false, false);
    for i in 0..n {
        let ra = rho_atm[0] + (rho_atm[1] - rho_atm[0]) * (i as f64 + 0.5) / n as f64;
        let o = at(ra);
        let stand_in_below = matches!(o.regime, Regime::StandIn(StandIn::Bridge | StandIn::Necked));
        seen_below |= stand_in_below;
        seen_above |= !stand_in_below;
        let (p0, big, small) = (fields(&o), fields(&at(ra + 1e-4)), fields(&at(ra + 1e-7)));
        for k in 0..p0.len() {
            let (d1, d2) = ((big[k] - p0[k]).abs(), (small[k] - p0[k]).abs());
            assert!(
                d2 <= 0.2 * d1 + 1e-8 * (1.0 + p0[k].abs()),
                "field {k} jumps in the load at rho_atm {ra}: {d1} then {d2}"
            );
        }
    }
    assert!(seen_below && seen_above, "the scan must cross the floor");
}

/// Every check below the floor for one model: over loads spread across `rho_atm` and
/// `m_sp_gas` with the gas/air density `ratio` (the necked regime's A_top within `tol_a_top`
/// of direct solves), and continuity in the load from `l0` over the densities `scan`.
fn check_low_fill(
    (d, m): (ShapeDesign, ShapeModel),
    [rho_atm, m_sp_gas]: [[f64; 2]; 2],
    ratio: f64,
    tol_a_top: f64,
    l0: ShapeLoad,
    scan: [f64; 2],
) {
    let spread = loads(rho_atm, ratio, m_sp_gas);
    check_model(&d, &m, &spread);
    check_accuracy(&d, &m, &spread, tol_a_top);
    check_load_continuity(&m, l0, scan, ratio);
}

#[test]
fn nevada_low_fill_extension() {
    // at 52 m3 the floor (about 43-57 m3 over the range) crosses the volume
    let l0 = ShapeLoad { v_total: 52.0, rho_atm: 1.0, rho_zp_gas: 0.14, m_sp_gas: 1.5, g: 9.79 };
    check_low_fill(nevada(), [[0.85, 1.15], [0.5, 3.0]], 0.14, 1.0, l0, [0.86, 1.14]);
}

#[test]
fn venus_low_fill_extension() {
    // a fill between the floors of the 55 km and 62 km densities
    let l0 = ShapeLoad { v_total: 600.0, rho_atm: 0.6, rho_zp_gas: 0.054, m_sp_gas: 8.0, g: 8.87 };
    check_low_fill(venus(), [[0.34, 1.3], [3.5, 19.0]], 0.09, 10.0, l0, [0.35, 1.0]);
}

/// Light loads at high density have no necked family (the bubble's opening angle at the
/// axis falls to zero before the zero-column fold): such a column borrows the nearest
/// column's family, and every state it contributes to is flagged as a stand-in.
#[test]
fn venus_columns_without_a_necked_family_borrow_and_flag() {
    let (d, _) = venus();
    let r = ShapeRange { rho_diff: [1.2, 2.35], m_net: [215.0, 300.0], v_min: None };
    let m = ShapeModel::with_grid(&d, &r, [3, 2, 17]).unwrap();
    let s = m.stats();
    assert!(s.necked_columns > 0 && s.necked_columns < 6, "{s:?}");
    // the densest, lightest corner has no family of its own
    let rho_atm = 2.34 / (1.0 - 0.09);
    let m_sp_gas = 215.5 - d.m_net(0.0, 0.09 * rho_atm);
    let corner = ShapeLoad { v_total: 1.0, rho_atm, rho_zp_gas: 0.09 * rho_atm, m_sp_gas, g: 8.87 };
    let g = LoadGroups::new(&d, &corner).unwrap();
    assert!(m.bvp().necked_fold(g).is_none());
    let [v_bot, v_top] = m.necked_range(&corner).unwrap().unwrap();
    let o = m.eval(&ShapeLoad { v_total: 0.5 * (v_bot + v_top), ..corner }).unwrap();
    assert_eq!(o.regime, Regime::StandIn(StandIn::Necked), "{o:?}");
    // a load on a column with its own family is not flagged
    let rho_atm = 1.2 / (1.0 - 0.09);
    let m_sp_gas = 300.0 - d.m_net(0.0, 0.09 * rho_atm);
    let own = ShapeLoad { v_total: 1.0, rho_atm, rho_zp_gas: 0.09 * rho_atm, m_sp_gas, g: 8.87 };
    let [v_bot, v_top] = m.necked_range(&own).unwrap().unwrap();
    let o = m.eval(&ShapeLoad { v_total: 0.5 * (v_bot + v_top), ..own }).unwrap();
    assert_eq!(o.regime, Regime::Necked, "{o:?}");
}
