//! The table builds over the Simulation's widest load range (docs/model-shape.md "Branch
//! gap", "Table"), for the Nevada design and the Venus preset design.
use aerobot_shape::*;

fn check_built(m: &ShapeModel) {
    let s = m.stats();
    assert!(s.nodes > 0);
    // every solved node meets the end conditions (rad, and m: the tolerance is per R_ZP_top)
    let tol = END_RESIDUAL_TOL * m.design().r_zp_top.max(1.0);
    assert!(s.max_end_residual <= tol, "end residual {} above {tol}", s.max_end_residual);
}

/// Before the branch-gap bridge this failed: "V = 72.18 m3 not bracketed by the path".
#[test]
fn low_density_heavy_nevada_range_builds_with_a_bridged_gap() {
    let d = ShapeDesign::nevada();
    let r = ShapeRange::for_flight(&d, [0.72, 1.4], [0.125, 0.16], [0.8, 2.5], None);
    let m = ShapeModel::new(&d, &r).unwrap();
    check_built(&m);
    assert!(m.stats().bridged_nodes > 0);
    // the table's corner column: lowest rho_diff, heaviest M_net
    let mut load =
        ShapeLoad { v_total: 70.0, rho_atm: 0.72, rho_zp_gas: 0.72 * 0.16, m_sp_gas: 2.5, g: 9.79 };
    let g = LoadGroups::new(&d, &load).unwrap();
    let p = m.bvp().path(g, f64::NEG_INFINITY, 0.02 * m.geometry().length()).unwrap();
    let [(uc, vc), (us, vs)] = p.gap.expect("branch gap at the corner column");
    assert!(vs < vc && vc < m.v_max() && vc - vs < 0.01 * m.v_max(), "gap ({vs}, {vc})");
    // both ends are exact, physical shapes on their branches
    let s2 = m.geometry().s_upper_tangent();
    assert!((uc.s_l - s2).abs() < 1e-9 && us.s_l > s2);
    for u in [uc, us] {
        let sol = m.bvp().solve_at_sl(g, u).unwrap();
        assert!(sol.theta_err.abs() < 1e-9 && sol.r_err.abs() < 1e-9);
        assert!(sol.overshoot <= 1e-8, "stretch {}", sol.overshoot);
    }
    // just above the sphere branch's start the shape would stretch the film
    let above = m.bvp().solve_at_sl(g, ShapeUnknowns { s_l: us.s_l - 1e-3, ..us }).unwrap();
    assert!(above.overshoot > 1e-6, "stretch above V_s {}", above.overshoot);
    // inside the gap: the direct solver says so, the table bridges it and flags it
    let v_mid = 0.5 * (vs + vc);
    assert!(matches!(m.bvp().solve_volume(g, v_mid), Err(ShapeError::BranchGap { .. })));
    load.v_total = v_mid;
    let o = m.eval(&load).unwrap();
    assert_eq!(o.regime, Regime::StandIn(StandIn::Gap));
    assert!(o.a_side.is_finite() && o.node_area.iter().all(|a| a.is_finite() && *a > 0.0));
    // outside it: exact solves, not flagged, and the table agrees with them
    for v in [vc + 0.3 * (m.v_max() - vc), vs - 2.0 * (vc - vs)] {
        load.v_total = v;
        let o = m.eval(&load).unwrap();
        assert_ne!(o.regime, Regime::StandIn(StandIn::Gap), "V = {v}");
        let b = m.solve_direct(&load).unwrap().output;
        assert!(
            (o.a_side - b.a_side).abs() < 0.02 && (o.a_top - b.a_top).abs() < 0.02,
            "V = {v}: {} vs {}",
            o.a_side,
            b.a_side
        );
    }
}

/// The Simulation's widest span (simulation.rs SHAPE_SPAN: rho_atm from 0.95 of the
/// full-envelope float density to twice the launch density, SP helium from none to all the
/// helium) at the Nevada and Venus preset launch states, on a coarse grid that keeps the
/// range's corner columns.
/// The table over the widest span's `rho_diff` and `m_net`, checked.
fn widest_span_table(d: &ShapeDesign, rho_diff: [f64; 2], m_net: [f64; 2]) -> ShapeModel {
    let m = ShapeModel::with_grid(d, &ShapeRange { rho_diff, m_net, v_min: None }, [3, 2, 9]).unwrap();
    check_built(&m);
    m
}

#[test]
fn widest_simulation_span_builds_for_nevada() {
    let d = ShapeDesign::nevada();
    widest_span_table(&d, [0.6234551421517605, 1.763973253993638], [37.26697432964359, 46.85386316712795]);
}

#[test]
fn widest_simulation_span_builds_for_venus() {
    let d = ShapeDesign::venus();
    let m = widest_span_table(
        &d,
        [0.2739906190111314, 1.6845180536421913],
        [228.32948450423788, 288.06092937397386],
    );
    // light loads at high density: the family ends where the film wraps round the SP
    // (the shooting's conditioning limit), not at a fold; the floor is still above V_SP
    assert!(m.v_min_all() > d.v_sp() && m.v_min_all() < m.v_max());
}

/// Before table nodes at the conditioning limit were bridged between their path points this
/// failed (found with the unit-tangent shooting, docs/model-shape.md "Conditioning limit"):
/// "shape BVP (beta, z_p) at fixed s_l did not converge: stalled at ... residual 1.29e-5
/// (table node V = 884.75 m3, lambda = 0.0735 m, mu = 125.4 m3)", the own range of the
/// Venus preset started neutral at 52 km with the design range's heaviest payload and
/// fittings.
#[test]
fn a_node_at_the_conditioning_limit_is_bridged_between_its_path_points() {
    // (the table does not depend on payload and fittings: the range's M_net holds them)
    let v = ShapeDesign::venus();
    let d = ShapeDesign { m_payload: 1.1 * v.m_payload, m_fittings: 1.1 * v.m_fittings, ..v };
    let r = ShapeRange {
        rho_diff: [0.28543984500052816, 2.3481157894488094],
        m_net: [232.53424855079857, 302.70381020272026],
        v_min: None,
    };
    let m = ShapeModel::new(&d, &r).unwrap();
    check_built(&m);
}
