use super::*;

#[test]
fn solar_eq21_and_night() {
    let a = [2.0, 10.0, 20.0, 30.0];
    let e = Irradiance {
        solar_direct: 1000.0,
        solar_up: 200.0,
        solar_down: 0.0,
        ir_up: 0.0,
        ir_down: 0.0,
        cos_zenith: 0.0,
        sin_zenith: 0.0,
    }
    .with_zenith(60f64.to_radians());
    let q = solar(0.1, &a, &e);
    assert!((q[0] - 0.1 * 2.0 * 200.0).abs() < 1e-12);
    assert_eq!(q[1], 0.0);
    let side = 0.1 * 20.0 * (100.0 + 1000.0 * 60f64.to_radians().sin() / std::f64::consts::PI);
    assert!((q[2] - side).abs() < 1e-9);
    assert!((q[3] - 0.1 * 30.0 * 500.0).abs() < 1e-9);
    // Sun below the horizon: only the upwelling part stays.
    let night = solar(0.1, &a, &e.with_zenith(100f64.to_radians()));
    assert_eq!(night[3], 0.0);
    assert!((night[2] - 0.1 * 20.0 * 100.0).abs() < 1e-12);
    // Zero absorptivity: nothing.
    assert_eq!(solar(0.0, &a, &e), [0.0; 4]);
    // Diffuse sky light D: the top gains alpha A_top D, the side alpha A_side D/2, the
    // bottom nothing, by day and by night alike.
    for zen in [60.0, 100.0] {
        let base = e.with_zenith(f64::to_radians(zen));
        let lit = solar(0.1, &a, &Irradiance { solar_down: 80.0, ..base });
        let q0 = solar(0.1, &a, &base);
        assert_eq!(lit[0], q0[0]);
        assert!((lit[2] - q0[2] - 0.1 * 20.0 * 40.0).abs() < 1e-9);
        assert!((lit[3] - q0[3] - 0.1 * 30.0 * 80.0).abs() < 1e-9);
    }
}

#[test]
fn ir_external_balances_at_radiative_equilibrium() {
    // A node at the temperature whose emission equals the absorbed flux is in balance.
    let e = Irradiance { ir_up: 400.0, ir_down: 300.0, ..Default::default() };
    let t_up = (400.0 / SIGMA).powf(0.25);
    let t_side = (350.0 / SIGMA).powf(0.25);
    let t_down = (300.0 / SIGMA).powf(0.25);
    let q = ir_external(0.5, &[1.0, 1.0, 2.0, 3.0], &[t_up, 250.0, t_side, t_down], &e);
    for v in [q[0], q[2], q[3]] {
        assert!(v.abs() < 1e-10, "{q:?}");
    }
    assert_eq!(q[1], 0.0);
}

#[test]
fn parallel_plates_and_enclosed_sphere_closed_forms() {
    // Two large parallel plates (f = 1, equal areas): q/A = sigma (T1^4-T2^4)/(1/e1+1/e2-1).
    let g = ir_conductance(0.8, 1.0, 0.5, 1.0, 1.0);
    assert!((g - SIGMA / (1.0 / 0.8 + 1.0 / 0.5 - 1.0)).abs() < 1e-20);
    // A small convex body (1) in a large enclosure (2), f12 = 1:
    // G = sigma A1 / (1/e1 + A1/A2 (1/e2 - 1)).
    let (a1, a2, e1, e2) = (1.0, 50.0, 0.3, 0.7);
    let g = ir_conductance(e1, a1, e2, a2, 1.0);
    let expect = SIGMA * a1 / (1.0 / e1 + a1 / a2 * (1.0 / e2 - 1.0));
    assert!((g - expect).abs() < 1e-12 * expect);
    // Black bodies: G = sigma A1 f12.
    assert!((ir_conductance(1.0, 2.0, 1.0, 3.0, 0.25) - SIGMA * 0.5).abs() < 1e-20);
    // Zero emissivity, area or view factor: no exchange, no NaN.
    assert_eq!(ir_conductance(0.0, 1.0, 0.5, 1.0, 1.0), 0.0);
    assert_eq!(ir_conductance(0.5, 1.0, 0.0, 1.0, 1.0), 0.0);
    assert_eq!(ir_conductance(0.5, 0.0, 0.5, 1.0, 1.0), 0.0);
    assert_eq!(ir_conductance(0.5, 1.0, 0.5, 1.0, 0.0), 0.0);
    assert_eq!(ir_gas_conductance(0.5, 0.0, 3.0), 0.0);
    assert!((ir_gas_conductance(1.0, 1.0, 3.0) - SIGMA * 3.0).abs() < 1e-20);
}

#[test]
fn view_factor_rows_sum_to_one_and_reciprocity_holds() {
    for a in [[3.0, 16.6, 20.0, 40.0], [9.0, 10.6, 8.0, 45.0], [0.5, 19.1, 30.0, 5.0]] {
        let v = view_factors(&a);
        let [a1, a2, a3, a4] = a;
        assert!((v.f12 + a1 / (a1 + a2) - 1.0).abs() < 1e-15, "sphere rows: f11 = A1/A");
        assert!((a1 * v.f12 - a2 * v.f21).abs() < 1e-12);
        assert!((v.f23 + v.f24 - 1.0).abs() < 1e-15, "convex node 2 sees only 3, 4");
        assert!((v.f32 + v.f33 + v.f34 - 1.0).abs() < 1e-15);
        assert!((v.f42 + v.f43 + v.f44 - 1.0).abs() < 1e-15);
        assert!((a2 * v.f23 - a3 * v.f32).abs() < 1e-12);
        assert!((a2 * v.f24 - a4 * v.f42).abs() < 1e-12);
        assert!((a3 * v.f34 - a4 * v.f43).abs() < 1e-12);
        for f in [v.f12, v.f21, v.f23, v.f24, v.f32, v.f33, v.f34, v.f42, v.f43, v.f44] {
            assert!((0.0..=1.0).contains(&f));
        }
    }
    assert_eq!(view_factors(&[0.0; 4]), ViewFactors::default());
}

#[test]
fn nusselt_relations() {
    assert_eq!(nusselt_natural(0.0), 2.0);
    assert!((nusselt_natural(1e8) - (2.0 + 0.6 * 100.0)).abs() < 1e-12);
    assert_eq!(nusselt_forced(0.0), 0.0);
    let re = 1e5;
    assert!((nusselt_forced(re) - 0.37 * re.powf(0.6)).abs() < 1e-12);
    let re = 1e6;
    assert!((nusselt_forced(re) - 0.74 * re.powf(0.6)).abs() < 1e-9);
    // Paper's values just outside the blend band, continuous and monotone inside it.
    let lo = RE_CRITICAL * 0.95;
    let hi = RE_CRITICAL * 1.05;
    assert!((nusselt_forced(lo) - 0.37 * lo.powf(0.6)).abs() < 1e-9);
    assert!((nusselt_forced(hi) - 0.74 * hi.powf(0.6)).abs() < 1e-9);
    let mut prev = 0.0;
    for i in 0..=1000 {
        let r = lo + (hi - lo) * i as f64 / 1000.0;
        let n = nusselt_forced(r);
        assert!(n >= prev);
        prev = n;
    }
}

#[test]
fn forced_coefficient_is_the_paper_relation_above_the_floor() {
    let p = GasProps { t: 300.0, rho: 1.0, mu: 1.8e-5, k: 0.026, cp: 1005.0 };
    for v in [0.1, 0.5, 1.5] {
        let re = reynolds(p.rho, v, 5.0, p.mu);
        let paper = 0.37 * re.powf(0.6) * p.k / 5.0;
        assert!((h_forced(v, 5.0, &p) - paper).abs() < 2e-3 * paper, "{v}");
    }
}

#[test]
fn rayleigh_and_reynolds_closed_forms() {
    // Air near 300 K.
    let p = GasProps { t: 300.0, rho: 1.16, mu: 1.85e-5, k: 0.0263, cp: 1007.0 };
    let ra = rayleigh(9.81, 10.0, 2.0, &p);
    let nu = p.mu / p.rho;
    let alpha = p.k / (p.rho * p.cp);
    let expect = 9.81 / 300.0 * 10.0 * 8.0 / (nu * alpha);
    assert!((ra - expect).abs() < 1e-9 * expect);
    assert_eq!(rayleigh(9.81, -10.0, 2.0, &p), ra);
    let re = reynolds(1.16, -2.0, 5.0, 1.85e-5);
    assert!((re - 1.16 * 2.0 * 5.0 / 1.85e-5).abs() < 1e-6);
    let h = h_natural(9.81, 10.0, 2.0, &p);
    let ra_r = rayleigh(9.81, 10f64.hypot(DT_FLOOR), 2.0, &p);
    assert!((h - (2.0 + 0.6 * ra_r.powf(0.25)) * p.k / 2.0).abs() < 1e-12);
    assert!((h - (2.0 + 0.6 * ra.powf(0.25)) * p.k / 2.0).abs() < 1e-6 * h);
    assert_eq!(h_forced(1.0, 0.0, &p), 0.0);
}

fn air() -> GasProps {
    GasProps { t: 290.0, rho: 1.0, mu: 1.8e-5, k: 0.025, cp: 1005.0 }
}

fn input() -> HeatInput {
    let he = GasProps { t: 290.0, rho: 0.15, mu: 2.0e-5, k: 0.15, cp: 5193.0 };
    HeatInput {
        area: [4.0, 15.6, 25.0, 40.0],
        t: [300.0, 295.0, 305.0, 310.0, 298.0, 296.0],
        irradiance: Irradiance {
            solar_direct: 900.0,
            solar_up: 150.0,
            solar_down: 0.0,
            ir_up: 420.0,
            ir_down: 330.0,
            cos_zenith: 1f64.cos(),
            sin_zenith: 1f64.sin(),
        },
        alpha_zp: 0.08,
        eps_zp: 0.52,
        eps_sp: 0.8,
        eps_gas: 0.0,
        atm: air(),
        zp_gas: he,
        sp_gas: he,
        l_outer: 5.0,
        l_zp: 3.0,
        l_sp: 2.5,
        v_rel: 1.5,
        g: 9.8,
        convection_scale: 1.0,
        external: ExternalConvection::Forced,
    }
}

#[test]
fn interior_exchanges_sum_to_zero_without_exterior() {
    // With no exterior coupling (no radiation in or out, no air convection) the heat
    // only moves between nodes: the total is zero.
    let mut h = input();
    h.irradiance = Irradiance::default();
    h.atm.k = 0.0; // no air convection
    h.eps_gas = 0.3;
    // Remove external emission by making the outer faces' emissivity zero is not
    // possible without also removing the interior ZP-film terms, so subtract it.
    let f = heat_flows(&h);
    let emitted: f64 = [0usize, 2, 3].iter().map(|&i| h.eps_zp * h.area[i] * SIGMA * h.t[i].powi(4)).sum();
    let total: f64 = f.q.iter().sum();
    assert!((total + emitted).abs() < 1e-9 * emitted, "{total} vs -{emitted}");
}

/// The default input with the films neither absorbing nor emitting: convection only.
fn without_radiation() -> HeatInput {
    let mut h = input();
    (h.alpha_zp, h.eps_zp, h.eps_sp) = (0.0, 0.0, 0.0);
    h
}

#[test]
fn everything_off_means_no_heat() {
    let mut h = without_radiation();
    h.convection_scale = 0.0;
    assert_eq!(heat_flows(&h).q, [0.0; 6]);
}

#[test]
fn convection_drives_toward_air_temperature() {
    let mut h = without_radiation();
    h.t = [300.0; 6];
    h.atm.t = 290.0;
    let f = heat_flows(&h);
    // Outer nodes lose heat to the colder air, gas and node 2 are in balance.
    assert!(f.q[0] < 0.0 && f.q[2] < 0.0 && f.q[3] < 0.0);
    assert_eq!(f.q[1], 0.0);
    assert_eq!(f.q[4], 0.0);
    assert_eq!(f.q[5], 0.0);
    let hf = h_forced(1.5, 5.0, &h.atm);
    assert!((f.q[3] - hf * 40.0 * -10.0).abs() < 1e-9);
    // Scale multiplies convection linearly.
    h.convection_scale = 3.0;
    assert!((heat_flows(&h).q[3] - 3.0 * f.q[3]).abs() < 1e-9);
    // At rest the forced relation keeps only its small regularisation floor;
    // max(forced, natural) keeps a natural-convection floor.
    h.convection_scale = 1.0;
    h.v_rel = 0.0;
    let floor = nusselt_forced(RE_FLOOR) * h.atm.k / 5.0;
    assert!((heat_flows(&h).q[3] - floor * 40.0 * -10.0).abs() < 1e-9);
    assert!(floor < 0.15);
    h.external = ExternalConvection::Max;
    let hn = h_natural_external(9.8, -10.0, 5.0, &h.atm, &ChurchillSphere::new(prandtl(&h.atm)));
    assert!((heat_flows(&h).q[3] - hn * 40.0 * -10.0).abs() < 1e-9);
    // The films report the coefficient (scale included) and the numbers it came from.
    let f = heat_flows(&h);
    assert!((f.external[3].h - hn).abs() < 1e-12 * hn);
    assert!((f.external[3].ra - rayleigh(9.8, 10.0, 5.0, &h.atm)).abs() < 1e-6 * f.external[3].ra);
    assert_eq!(f.external[3].re, 0.0);
    assert_eq!(f.external[1], ExternalFilm::default());
    h.convection_scale = 2.5;
    assert!((heat_flows(&h).external[3].h - 2.5 * hn).abs() < 1e-12 * hn);
}

/// Churchill's law as written in the handbook, term by term.
fn churchill_closed_form(ra: f64, pr: f64) -> f64 {
    let psi = 1.0 + (0.469 / pr).powf(9.0 / 16.0);
    2.0 + 0.589 * ra.powf(0.25) / psi.powf(4.0 / 9.0)
        * (1.0 + 7.44e-8 * ra / psi.powf(16.0 / 9.0)).powf(1.0 / 12.0)
}

#[test]
fn churchill_sphere_matches_its_closed_form() {
    for pr in [0.2, 0.68, 0.71, 0.75, 1.0, 7.0] {
        for ra in [0.0, 1e-3, 1.0, 1e4, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13] {
            let n = nusselt_churchill(ra, pr);
            let expect = churchill_closed_form(ra, pr);
            assert!((n - expect).abs() < 1e-12 * expect, "Ra {ra} Pr {pr}: {n} vs {expect}");
        }
    }
    // Published values of the same law (the `ht` library, checked there against the
    // handbook): Pr 0.7 at Gr 10 and Gr 1e7 (Ra = Gr Pr).
    assert!((nusselt_churchill(7.0, 0.7) - 2.738_104_002_574_638).abs() < 1e-9);
    assert!((nusselt_churchill(7.0e6, 0.7) - 25.670_869_440_317_578).abs() < 1e-9);
}

#[test]
fn churchill_sphere_limits() {
    // Ra -> 0: pure conduction from a sphere, Nu = 2.
    assert_eq!(nusselt_churchill(0.0, 0.71), 2.0);
    assert!((nusselt_churchill(1e-8, 0.71) - 2.0).abs() < 1e-2);
    // Large Ra: the local slope d ln(Nu - 2) / d ln Ra goes to 1/3 (turbulent), and at
    // small Ra it is the laminar 1/4.
    let slope = |ra: f64| {
        let n = |r: f64| (nusselt_churchill(r, 0.71) - 2.0).ln();
        (n(ra * 1.01) - n(ra / 1.01)) / (1.01f64.ln() * 2.0)
    };
    assert!((slope(1e4) - 0.25).abs() < 1e-3, "{}", slope(1e4));
    assert!((slope(1e14) - 1.0 / 3.0).abs() < 2e-3, "{}", slope(1e14));
    assert!(slope(1e11) > 0.3);
    // Turbulent asymptote 0.589 (7.44e-8)^(1/12) Ra^(1/3) / psi^(4/9 + 4/27).
    let psi: f64 = 1.0 + (0.469f64 / 0.71).powf(9.0 / 16.0);
    let asym = 0.589 * 7.44e-8f64.powf(1.0 / 12.0) / psi.powf(4.0 / 9.0 + 4.0 / 27.0);
    let ra = 1e20;
    assert!((nusselt_churchill(ra, 0.71) / (asym * ra.powf(1.0 / 3.0)) - 1.0).abs() < 1e-3);
    // No Prandtl number (no conductivity): conduction only, no NaN.
    assert_eq!(nusselt_churchill(1e10, 0.0), 2.0);
}

#[test]
fn churchill_against_the_paper_law_inside_and_outside() {
    // Inside the envelopes (helium, Pr 0.68, Ra 1e8-1e9) the paper's laminar law stays
    // within 20 % of Churchill's: it is kept there.
    for ra in [1e8, 3e8, 1e9] {
        let r = nusselt_natural(ra) / nusselt_churchill(ra, 0.68);
        assert!((r - 1.0).abs() < 0.2, "Ra {ra}: ratio {r}");
    }
    // Outside at balloon scale (air Pr 0.71, Ra 1e11-1e12) the laminar law falls short
    // by 1.4-1.8.
    for (ra, lo, hi) in [(1e11, 1.35, 1.55), (1e12, 1.65, 1.9)] {
        let r = nusselt_churchill(ra, 0.71) / nusselt_natural(ra);
        assert!(r > lo && r < hi, "Ra {ra}: ratio {r}");
    }
}

#[test]
fn prandtl_of_air() {
    let p = GasProps { t: 300.0, rho: 1.16, mu: 1.85e-5, k: 0.0263, cp: 1007.0 };
    assert!((prandtl(&p) - 0.708).abs() < 0.002);
    assert_eq!(prandtl(&GasProps { k: 0.0, ..p }), 0.0);
}
