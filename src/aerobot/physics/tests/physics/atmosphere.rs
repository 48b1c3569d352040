//! Tests of `aerobot_physics::atmosphere` and `aerobot_physics::gas` against the US Standard
//! Atmosphere 1976, VIRA, the paper's Table 1, hydrostatics and tabulated gas properties.

use aerobot_physics::atmosphere::{
    planet, us1976, vira, AtmState, Atmosphere, AtmosphereError, EARTH, VENUS, VIRA_LOW_LATITUDE,
};
use aerobot_physics::gas::{Gas, EARTH_AIR, HELIUM, VENUS_CO2_N2};
use aerobot_physics::Planet;
use proptest::prelude::*;

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

fn assert_close(what: &str, got: f64, want: f64, tol: f64) {
    assert!((got - want).abs() <= tol, "{what}: got {got}, want {want} +- {tol} (off by {})", got - want);
}

// ------------------------------------------------------------------------------------
// US Standard Atmosphere 1976
// ------------------------------------------------------------------------------------

/// /work/shared/data/us1976-reference.csv (z m, T K, p Pa, rho kg/m3, g m/s2); values
/// rounded as in the file, which agree across independent implementations to 0.02 Pa.
const US1976_REFERENCE: [[f64; 5]; 4] = [
    [0.0, 288.150, 101325.0, 1.22500, 9.80665],
    [1000.0, 281.651, 89876.3, 1.11166, 9.80357],
    [2000.0, 275.154, 79501.4, 1.00655, 9.80048],
    [3000.0, 268.659, 70121.2, 0.90925, 9.79740],
];

#[test]
fn us1976_matches_reference_file() {
    for [z, t, p, rho, g] in US1976_REFERENCE {
        let s = us1976(z).unwrap();
        assert_close(&format!("T({z})"), s.t, t, 0.0006);
        assert_close(&format!("p({z})"), s.p, p, 0.05);
        assert_close(&format!("rho({z})"), s.rho, rho, 0.000006);
        assert_close(&format!("g({z})"), EARTH.gravity(z), g, 0.000006);
        assert_eq!(planet(Planet::Earth).gravity(z), EARTH.gravity(z));
        assert!(!s.extrapolated);
    }
    // Troposphere lapse rate in geometric altitude: -6.5 K/km' (dH/dz)^2 at sea level.
    assert_close("dT/dz(0)", us1976(0.0).unwrap().dtdz, -6.5e-3, 1e-15);
}

/// The standard's layer table (Table 4: geopotential base heights, gradients, and the
/// base pressures it tabulates rounded), recomputed independently layer by layer.
#[test]
fn us1976_layer_bases_and_continuity() {
    let h_b = [0.0, 11e3, 20e3, 32e3, 47e3, 51e3, 71e3, 84_852.0];
    let l_b = [-6.5e-3, 0.0, 1e-3, 2.8e-3, 0.0, -2.8e-3, -2e-3];
    let tabulated = [101325.0, 22632.06, 5474.889, 868.0187, 110.9063, 66.93887, 3.956420, 0.3733836];
    let r = 8314.32 / 28.9644;
    let g0 = 9.80665;
    let (mut t, mut p) = (288.15, 101325.0);
    for i in 0..8 {
        let z = EARTH.geometric(h_b[i]);
        if z <= 86_000.0 {
            let s = us1976(z).unwrap();
            assert!(rel(s.p, p) < 1e-12, "base {i}: p {} vs {p}", s.p);
            assert!((s.t - t).abs() < 1e-9, "base {i}: T {} vs {t}", s.t);
            // Continuity across the base (the layer switch).
            if i > 0 {
                let below = us1976(z - 1e-3).unwrap();
                let above = us1976(z + 1e-3).unwrap();
                assert!(rel(below.p, above.p) < 1e-6);
                assert!((below.t - above.t).abs() < 1e-5);
            }
        }
        assert!(rel(p, tabulated[i]) < 1e-6, "layer {i} base pressure {p}");
        if i < 7 {
            let dh = h_b[i + 1] - h_b[i];
            let t_next = t + l_b[i] * dh;
            p = if l_b[i] == 0.0 {
                p * f64::exp(-g0 * dh / (r * t))
            } else {
                p * (t_next / t).powf(-g0 / (r * l_b[i]))
            };
            t = t_next;
        }
    }
    // Top of the model: 86 km geometric = 84.852 km' (T_M 186.946 K, p 0.37338 Pa).
    let top = us1976(86_000.0).unwrap();
    assert_close("T(86 km)", top.t, 186.946, 0.001);
    assert!(rel(top.p, 0.37338) < 1e-4, "p(86 km) = {}", top.p);
}

#[test]
fn us1976_range_and_errors() {
    assert!(us1976(-5000.0).is_ok());
    let e = us1976(91234.5).unwrap_err();
    assert_eq!(e.to_string(), "altitude 91234.5 m is above the US 1976 model's 86 km limit");
    let e = us1976(-5000.5).unwrap_err();
    assert_eq!(e.to_string(), "altitude -5000.5 m is below the US 1976 model's -5 km limit");
    let e = us1976(f64::NAN).unwrap_err();
    assert!(matches!(e, AtmosphereError::NotFinite { .. }));
    assert!(e.to_string().contains("altitude z = NaN"), "{e}");
    assert!(us1976(f64::INFINITY).is_err());
}

// ------------------------------------------------------------------------------------
// Paper Table 1 (Earth US 1976 + 20 K; Venus VIRA)
// ------------------------------------------------------------------------------------

/// Paper Table 1 (data/table1.csv): the rows of `planet`, as altitude km, density kg/m3 and
/// temperature C (Earth with T_offset = +20 K).
fn table1(planet: &str) -> Vec<[f64; 3]> {
    include_str!("data/table1.csv")
        .lines()
        .filter(|l| l.starts_with(&format!("{planet},")))
        .map(|l| {
            let v: Vec<f64> = l.split(',').skip(1).map(|x| x.parse().unwrap()).collect();
            [v[0], v[1], v[2]]
        })
        .collect()
}

#[test]
fn table1_has_every_row() {
    assert_eq!((table1("earth").len(), table1("venus").len()), (10, 11));
}

/// Table 1's Earth altitudes behave as geopotential heights: evaluated there, every
/// density and temperature matches the table to its rounding (temperatures exactly
/// halfway, such as 27.85, are rounded up in the table).
/// Table 1's rows for `planet` with `atm` evaluated at `at(altitude [m])`: the altitude
/// [km], the state, and the table's density and temperature [C].
fn at_table1(planet: &str, atm: Atmosphere, at: impl Fn(f64) -> f64) -> Vec<(f64, AtmState, f64, f64)> {
    table1(planet).into_iter().map(|[km, rho, t_c]| (km, atm.at(at(km * 1e3)).unwrap(), rho, t_c)).collect()
}

#[test]
fn table1_earth_at_geopotential_heights() {
    let earth = Atmosphere::Earth { t_offset: 20.0 };
    for (h_km, s, rho, t_c) in at_table1("earth", earth, |h| EARTH.geometric(h)) {
        assert_close(&format!("rho({h_km})"), s.rho, rho, 0.005);
        assert_close(&format!("T({h_km})"), s.t - 273.15, t_c, 0.0501);
    }
}

/// At geometric altitudes (docs/requirements.md section 3: the built-in atmosphere takes geometric altitude) the
/// table is matched within 0.0051 kg/m3 and 0.12 K: the geometric-geopotential difference
/// (18 m at 10.8 km) is what separates the two tests.
#[test]
fn table1_earth_at_geometric_altitudes() {
    for (z_km, s, rho, t_c) in at_table1("earth", Atmosphere::Earth { t_offset: 20.0 }, |z| z) {
        let std = us1976(z_km * 1e3).unwrap();
        assert_eq!(s.p, std.p, "offset must leave pressure standard");
        assert_close("T offset", s.t - std.t, 20.0, 1e-12);
        assert_close("ideal gas", s.rho, s.p / (EARTH_AIR.r_specific * s.t), 1e-15);
        assert_close(&format!("rho({z_km})"), s.rho, rho, 0.0052);
        assert_close(&format!("T({z_km})"), s.t - 273.15, t_c, 0.12);
    }
}

#[test]
fn table1_venus() {
    let atm = Atmosphere::Venus { t_offset: 0.0 };
    for (z_km, s, rho, t_c) in at_table1("venus", atm, |z| z) {
        assert_eq!(s, vira(z_km * 1e3).unwrap());
        assert_close(&format!("T({z_km})"), s.t - 273.15, t_c, 0.0501);
        // 61 km is not a VIRA level. Interpolating ln p (VIRA's recommendation) gives
        // 0.399 kg/m3; the table's 0.41 is the linear interpolation of the tabulated
        // densities, (0.4694 + 0.3411)/2 = 0.405. Every VIRA level matches to rounding.
        let tol = if z_km == 61.0 { 0.011 } else { 0.005 };
        assert_close(&format!("rho({z_km})"), s.rho, rho, tol);
    }
    let s61 = atm.at(61e3).unwrap();
    assert_close("rho(61) ln-p interpolation", s61.rho, 0.3994, 0.0001);
}

// ------------------------------------------------------------------------------------
// VIRA
// ------------------------------------------------------------------------------------

#[test]
fn vira_levels_exact_and_gravity_column() {
    assert_eq!(VIRA_LOW_LATITUDE.len(), 18);
    for l in VIRA_LOW_LATITUDE {
        let s = vira(l.z).unwrap();
        assert_eq!(s.p, l.p, "p at {} m", l.z);
        assert_eq!(s.t, l.t, "T at {} m", l.z);
        assert!(!s.extrapolated, "{} m", l.z);
        assert_eq!(s.rho, l.p / (191.4 * l.t));
        // Tabulated density includes compressibility Z = 0.997-0.9996.
        let z_factor = s.rho / l.rho;
        assert!((0.9965..=1.0).contains(&z_factor), "Z at {} m: {z_factor}", l.z);
        assert_close(&format!("g({})", l.z), VENUS.gravity(l.z), l.g, 0.001);
    }
    assert_eq!(planet(Planet::Venus), VENUS);
}

#[test]
fn vira_interpolates_ln_p_and_t() {
    let (a, b) = (vira(60e3).unwrap(), vira(62e3).unwrap());
    let s = vira(61e3).unwrap();
    assert!(rel(s.p, (a.p * b.p).sqrt()) < 1e-13, "p(61) = {}", s.p);
    assert_close("T(61)", s.t, 0.5 * (a.t + b.t), 1e-12);
    assert_close("dT/dz(61)", s.dtdz, (254.5 - 262.8) / 2000.0, 1e-15);
    // A quarter of the way: ln p at weight 1/4.
    let q = vira(60.5e3).unwrap();
    assert!(rel(q.p, a.p.powf(0.75) * b.p.powf(0.25)) < 1e-13);
    assert_close("T(60.5)", q.t, 262.8 + 0.25 * (254.5 - 262.8), 1e-12);
}

fn fd_hydrostatic_residual(atm: &Atmosphere, z: f64) -> f64 {
    let h = 0.5;
    let (lo, hi, mid) = (atm.at(z - h).unwrap(), atm.at(z + h).unwrap(), atm.at(z).unwrap());
    let dpdz = (hi.p - lo.p) / (2.0 * h);
    let rho_g = mid.rho * atm.gravity(z);
    ((dpdz + rho_g) / rho_g).abs()
}

#[test]
fn vira_extrapolation() {
    // Continuous at both ends, flagged outside.
    let lo = vira(48e3 - 1e-6).unwrap();
    assert!(lo.extrapolated);
    assert!(rel(lo.p, 137_500.0) < 1e-9 && (lo.t - 366.4).abs() < 1e-6);
    let hi = vira(70e3 + 1e-6).unwrap();
    assert!(hi.extrapolated);
    assert!(rel(hi.p, 3690.0) < 1e-9 && (hi.t - 229.8).abs() < 1e-6);
    // End-segment lapse rates: -7.8 K/km below, -2.8 K/km above (to the local-geopotential
    // second-order term lapse dz^2/(R + z): 0.08 K at 8 km, 0.05 K at 10 km).
    assert_close("T(40 km)", vira(40e3).unwrap().t, 366.4 + 7.8 * 8.0, 0.09);
    assert_close("T(80 km)", vira(80e3).unwrap().t, 229.8 - 2.8 * 10.0, 0.05);
    // Hydrostatic in the extrapolated parts (exactly, up to the finite difference).
    let atm = Atmosphere::Venus { t_offset: 0.0 };
    for z in [10e3, 40e3, 47e3, 71e3, 90e3] {
        let r = fd_hydrostatic_residual(&atm, z);
        assert!(r < 1e-6, "hydrostatic residual {r} at {z} m");
    }
    // Within the table, ln-p interpolation is hydrostatic only approximately (VIRA's own
    // consistency): residual below 1% at mid-segment.
    for z in [50.5e3, 55.5e3, 61e3, 67e3] {
        let r = fd_hydrostatic_residual(&atm, z);
        assert!(r < 0.01, "VIRA hydrostatic residual {r} at {z} m");
    }
    // Pressure keeps rising downwards, to the order of magnitude of the surface (VIRA
    // 92 bar at 0 km: a polytrope with -7.8 K/km is a rough model of the deep atmosphere).
    let surface = vira(0.0).unwrap();
    assert!(surface.p > 3e6 && surface.p < 2e7, "p(0) = {}", surface.p);
    let e = vira(100_000.5).unwrap_err();
    assert!(e.to_string().contains("above the VIRA"), "{e}");
    assert!(vira(-0.5).is_err());
    assert!(vira(f64::NAN).is_err());
}

// ------------------------------------------------------------------------------------
// Offsets and the External atmosphere
// ------------------------------------------------------------------------------------

#[test]
fn offsets_and_their_errors() {
    let s = Atmosphere::Venus { t_offset: 10.0 }.at(55e3).unwrap();
    assert_eq!(s.p, 53_140.0);
    assert_eq!(s.t, 312.3);
    assert_eq!(s.rho, 53_140.0 / (191.4 * 312.3));
    let e = Atmosphere::Earth { t_offset: -300.0 }.at(0.0).unwrap_err();
    assert!(matches!(e, AtmosphereError::TemperatureNotPositive { .. }));
    assert!(e.to_string().contains("temperature -11.85"), "{e}");
    let e = Atmosphere::Earth { t_offset: f64::NAN }.at(0.0).unwrap_err();
    assert!(e.to_string().contains("T_offset"), "{e}");
    let e = Atmosphere::Earth { t_offset: 0.0 }.at(f64::NAN).unwrap_err();
    assert!(e.to_string().contains("altitude z"), "{e}");
    assert_eq!(Atmosphere::built_in(Planet::Venus, 3.0), Atmosphere::Venus { t_offset: 3.0 });
    assert_eq!(Atmosphere::built_in(Planet::Earth, 3.0).gas(), EARTH_AIR);
}

fn external(lapse: f64) -> Atmosphere {
    Atmosphere::external(Planet::Earth, 1300.0, 86_000.0, 290.0, lapse).unwrap()
}

#[test]
fn external_returns_inputs_at_z_ref() {
    for lapse in [-6.5e-3, 0.0, 1e-2, 4.5e-5] {
        let s = external(lapse).at(1300.0).unwrap();
        assert_eq!((s.p, s.t), (86_000.0, 290.0));
        assert_eq!(s.rho, 86_000.0 / (EARTH_AIR.r_specific * 290.0));
        assert_close("dT/dz at z_ref", s.dtdz, lapse, 1e-18);
        assert!(!s.extrapolated);
    }
    let v = Atmosphere::external(Planet::Venus, 55e3, 53_140.0, 302.3, -10e-3).unwrap();
    assert_eq!(v.at(55e3).unwrap().rho, 53_140.0 / (191.4 * 302.3));
    assert_eq!(v.gas(), VENUS_CO2_N2);
}

#[test]
fn external_is_hydrostatic() {
    // Includes the lapse rate T_ref/(R + z_ref) that would make a naive closed form in z
    // singular.
    for lapse in [-9.8e-3, -6.5e-3, 0.0, 1e-9, 290.0 / (6_356_766.0 + 1300.0), 5e-3] {
        let atm = external(lapse);
        for z in [800.0, 1300.0, 1301.0, 2000.0, 6000.0] {
            let r = fd_hydrostatic_residual(&atm, z);
            assert!(r < 1e-6, "lapse {lapse}: residual {r} at {z} m");
        }
    }
}

/// RK4 integration of dp/dz = -p g(z) / (R T(z)) with T linear in z, as a check of the
/// closed form (which is linear in the local geopotential height instead).
fn integrate(p0: f64, t0: f64, lapse: f64, z0: f64, z1: f64) -> f64 {
    let f = |z: f64, p: f64| -p * EARTH.gravity(z) / (EARTH_AIR.r_specific * (t0 + lapse * (z - z0)));
    let n = 2000;
    let h = (z1 - z0) / n as f64;
    let (mut z, mut p) = (z0, p0);
    for _ in 0..n {
        let k1 = f(z, p);
        let k2 = f(z + h / 2.0, p + h / 2.0 * k1);
        let k3 = f(z + h / 2.0, p + h / 2.0 * k2);
        let k4 = f(z + h, p + h * k3);
        p += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        z += h;
    }
    p
}

#[test]
fn external_lapse_form_and_isothermal_limit() {
    // Closed form vs numerical integration in z over a long 1 km step: they differ only by
    // the second-order temperature difference |lapse| dz^2/(R + z) (1.5e-3 K at
    // -9.8 K/km), i.e. < 1e-6 in pressure.
    for lapse in [-9.8e-3, -6.5e-3, 0.0, 3e-3] {
        let s = external(lapse).at(2300.0).unwrap();
        let p_num = integrate(86_000.0, 290.0, lapse, 1300.0, 2300.0);
        assert!(rel(s.p, p_num) < 1e-6, "lapse {lapse}: {} vs {p_num}", s.p);
        let second_order = lapse.abs() * 1000.0 * 1000.0 / (EARTH.radius + 2300.0);
        assert_close("T(2300)", s.t, 290.0 + lapse * 1000.0, 1.0001 * second_order + 1e-12);
    }
    // Isothermal: exact exponential in geopotential height.
    let iso = external(0.0);
    let dz = 500.0;
    let r0 = EARTH.radius + 1300.0;
    let dh = r0 * dz / (r0 + dz);
    let p_iso = 86_000.0 * (-EARTH.gravity(1300.0) * dh / (EARTH_AIR.r_specific * 290.0)).exp();
    assert!(rel(iso.at(1800.0).unwrap().p, p_iso) < 1e-14);
    // The lapse-rate form tends smoothly to the isothermal one.
    for lapse in [1e-15, 1e-12, 1e-9] {
        let p = external(lapse).at(1800.0).unwrap().p;
        assert!(rel(p, p_iso) < 1e-9 * (lapse / 1e-9).max(1e-6), "lapse {lapse}: {p}");
    }
    let (pm, pp) = (external(-1e-6).at(1800.0).unwrap().p, external(1e-6).at(1800.0).unwrap().p);
    assert!(pm < p_iso && p_iso < pp, "warmer aloft means slower pressure decrease");
    assert!(rel(0.5 * (pm + pp), p_iso) < 1e-12);
}

/// With the US 1976 state and gradient at z_ref, the external atmosphere reproduces the
/// standard within the layer: same closed form, referenced at z_ref.
#[test]
fn external_reproduces_us1976_in_a_layer() {
    let s0 = us1976(1300.0).unwrap();
    let atm = Atmosphere::external(Planet::Earth, 1300.0, s0.p, s0.t, s0.dtdz).unwrap();
    for z in [0.0, 1000.0, 2300.0, 8000.0] {
        let (a, b) = (atm.at(z).unwrap(), us1976(z).unwrap());
        assert!(rel(a.p, b.p) < 1e-11, "p({z}): {} vs {}", a.p, b.p);
        assert_close("T", a.t, b.t, 1e-9);
        assert_close("dT/dz", a.dtdz, b.dtdz, 1e-15);
    }
}

#[test]
fn external_errors() {
    let msg = |r: Result<Atmosphere, AtmosphereError>| r.unwrap_err().to_string();
    assert_eq!(
        msg(Atmosphere::external(Planet::Earth, 0.0, -3.0, 290.0, 0.0)),
        "P_atm_in = -3 Pa must be positive"
    );
    assert_eq!(
        msg(Atmosphere::external(Planet::Earth, 0.0, 1e5, 0.0, 0.0)),
        "T_atm_in = 0 K must be positive"
    );
    assert!(msg(Atmosphere::external(Planet::Earth, 0.0, 1e5, f64::NAN, 0.0)).contains("T_atm_in = NaN"));
    assert!(msg(Atmosphere::external(Planet::Earth, f64::NAN, 1e5, 290.0, 0.0)).contains("z_ref"));
    assert!(msg(Atmosphere::external(Planet::Earth, 0.0, 1e5, 290.0, f64::INFINITY)).contains("lapse"));
    // The enum can be built directly (it is deserialized): at() validates too.
    let raw =
        Atmosphere::External { z_ref: 0.0, p_ref: f64::NAN, t_ref: 290.0, lapse: 0.0, planet: Planet::Earth };
    assert!(raw.at(0.0).unwrap_err().to_string().contains("P_atm_in = NaN"));
    // Lapse rate carried to a non-positive temperature.
    let cold = Atmosphere::external(Planet::Earth, 0.0, 1e5, 100.0, -1e-2).unwrap();
    let e = cold.at(20_000.0).unwrap_err();
    assert!(matches!(e, AtmosphereError::TemperatureNotPositive { .. }), "{e}");
    // Local model only.
    let e = external(0.0).at(60_000.0).unwrap_err();
    assert!(e.to_string().contains("altitude 60000 m is above"), "{e}");
    assert!(external(0.0).at(f64::NAN).is_err());
}

// ------------------------------------------------------------------------------------
// Properties over the valid ranges
// ------------------------------------------------------------------------------------

fn check_state(s: &AtmState) {
    assert!(s.p.is_finite() && s.p > 0.0, "{s:?}");
    assert!(s.t.is_finite() && s.t > 0.0, "{s:?}");
    assert!(s.rho.is_finite() && s.rho > 0.0, "{s:?}");
    assert!(s.dtdz.is_finite(), "{s:?}");
}

/// The states of `atm` at `z1` and above it at `z2`: both physical, the pressure lower above.
fn falls(atm: &Atmosphere, z1: f64, z2: f64) -> Result<(AtmState, AtmState), TestCaseError> {
    let (a, b) = (atm.at(z1).unwrap(), atm.at(z2).unwrap());
    check_state(&a);
    check_state(&b);
    prop_assert!(b.p < a.p, "p({z2}) = {} >= p({z1}) = {}", b.p, a.p);
    Ok((a, b))
}

proptest! {
    #[test]
    fn us1976_pressure_decreases(z1 in -5000.0..86000.0f64, dz in 1e-3..20000.0f64, off in -60.0..60.0f64) {
        let z2 = (z1 + dz).min(86_000.0);
        prop_assume!(z2 > z1);
        falls(&Atmosphere::Earth { t_offset: off }, z1, z2)?;
    }

    #[test]
    fn vira_pressure_decreases(z1 in 0.0..100000.0f64, dz in 1e-3..20000.0f64, off in -60.0..60.0f64) {
        let z2 = (z1 + dz).min(100_000.0);
        prop_assume!(z2 > z1);
        let (a, _) = falls(&Atmosphere::Venus { t_offset: off }, z1, z2)?;
        prop_assert_eq!(a.extrapolated, !(48e3..=70e3).contains(&z1));
    }

    #[test]
    fn external_pressure_decreases(z1 in -2000.0..4000.0f64, dz in 1e-2..2000.0f64,
                                   lapse in -0.01..0.01f64, t_ref in 200.0..350.0f64) {
        let atm = Atmosphere::external(Planet::Venus, 1000.0, 50_000.0, t_ref, lapse).unwrap();
        falls(&atm, z1, z1 + dz)?;
    }
}

// ------------------------------------------------------------------------------------
// Gas properties
// ------------------------------------------------------------------------------------

/// (T K, mu Pa s, k W/(m K)) for each gas, from property tables: Incropera & DeWitt,
/// Fundamentals of Heat and Mass Transfer, Table A.4 (air, CO2, helium at 400 K) and the
/// NIST Chemistry WebBook (helium at 200 and 300 K). Agreement required: 3%.
const AIR: [[f64; 3]; 6] = [
    [200.0, 132.5e-7, 18.1e-3],
    [250.0, 159.6e-7, 22.3e-3],
    [300.0, 184.6e-7, 26.3e-3],
    [350.0, 208.2e-7, 30.0e-3],
    [400.0, 230.1e-7, 33.8e-3],
    [500.0, 270.1e-7, 40.7e-3],
];
const CO2: [[f64; 3]; 4] = [
    [280.0, 140.0e-7, 15.20e-3],
    [300.0, 149.0e-7, 16.55e-3],
    [350.0, 172.0e-7, 20.47e-3],
    [400.0, 193.0e-7, 24.3e-3],
];
const HE: [[f64; 3]; 3] =
    [[200.0, 151.0e-7, 117.0e-3], [300.0, 199.0e-7, 155.0e-3], [400.0, 243.0e-7, 187.0e-3]];

fn check_table(gas: &Gas, rows: &[[f64; 3]]) {
    for &[t, mu, k] in rows {
        let (m, c) = (gas.viscosity(t), gas.conductivity(t));
        assert!(rel(m, mu) < 0.03, "{} mu({t}) = {m}, table {mu}", gas.name);
        assert!(rel(c, k) < 0.03, "{} k({t}) = {c}, table {k}", gas.name);
    }
}

#[test]
fn transport_properties_match_tables() {
    check_table(&EARTH_AIR, &AIR);
    check_table(&VENUS_CO2_N2, &CO2);
    check_table(&HELIUM, &HE);
    // Tighter at the reference temperature of each law.
    assert!(rel(EARTH_AIR.viscosity(300.0), 1.846e-5) < 0.002);
    assert!(rel(EARTH_AIR.conductivity(300.0), 0.0263) < 0.005);
    assert!(rel(VENUS_CO2_N2.viscosity(273.0), 1.370e-5) < 1e-12);
    assert!(rel(VENUS_CO2_N2.conductivity(273.0), 0.0146) < 1e-12);
    assert!(rel(HELIUM.viscosity(300.0), 1.99e-5) < 0.005);
    // Prandtl numbers: air 0.71; monatomic helium 2/3 (Eucken).
    assert!(rel(EARTH_AIR.prandtl(300.0), 0.707) < 0.01);
    assert!(rel(HELIUM.prandtl(300.0), 2.0 / 3.0) < 0.02);
    // Monotonic in temperature over 150-500 K (gas transport properties rise with T).
    for gas in [HELIUM, EARTH_AIR, VENUS_CO2_N2] {
        let mut prev = (0.0, 0.0);
        for i in 0..=35 {
            let t = 150.0 + 10.0 * i as f64;
            let now = (gas.viscosity(t), gas.conductivity(t));
            assert!(now.0 > prev.0 && now.1 > prev.1, "{} at {t} K", gas.name);
            prev = now;
        }
    }
}

#[test]
fn thermodynamic_constants() {
    assert!(rel(HELIUM.r_specific, 2077.26) < 1e-5);
    assert!(rel(HELIUM.gamma(), 5.0 / 3.0) < 1e-14);
    assert!(rel(HELIUM.cv(), 1.5 * HELIUM.r_specific) < 1e-14);
    assert!(rel(EARTH_AIR.r_specific, 287.05287) < 1e-6);
    assert!(rel(EARTH_AIR.gamma(), 1.4) < 1e-14);
    assert_eq!(VENUS_CO2_N2.r_specific, 191.4);
    assert!(rel(VENUS_CO2_N2.gamma(), 850.0 / (850.0 - 191.4)) < 1e-14);
    // Helium at sea-level standard conditions: 0.1692 kg/m3.
    assert!(rel(HELIUM.density(101_325.0, 288.15), 0.16928) < 1e-4);
    assert_eq!(EARTH_AIR.density(101_325.0, 288.15), us1976(0.0).unwrap().rho);
}

#[test]
fn closed_form_dpdz_is_the_derivative_of_the_pressure() {
    // Against a central difference of `at`'s own pressure over +-0.5 m, whose truncation
    // error is about (0.5 m / 8 km)^2/6 ~ 1e-9 relative; away from layer and table nodes.
    let atms = [
        Atmosphere::Earth { t_offset: 0.0 },
        Atmosphere::Earth { t_offset: 20.0 },
        Atmosphere::Earth { t_offset: -15.0 },
        Atmosphere::Venus { t_offset: 0.0 },
        Atmosphere::Venus { t_offset: 10.0 },
        external(-6.5e-3),
        external(0.0),
        external(1e-2),
        Atmosphere::external(Planet::Venus, 55e3, 53_140.0, 302.3, -10e-3).unwrap(),
    ];
    for atm in atms {
        let zs: &[f64] = match atm.planet() {
            Planet::Earth => &[-1234.5, 0.3, 1300.0, 2000.7, 5432.1, 15_000.3, 30_000.2],
            Planet::Venus => &[30_000.3, 47_900.2, 52_500.1, 55_300.4, 61_234.5, 71_000.6],
        };
        for &z in zs {
            let (s, dpdz) = atm.at_with_dpdz(z).unwrap();
            assert_eq!(s, atm.at(z).unwrap(), "{atm:?} at {z} m");
            let fd = (atm.at(z + 0.5).unwrap().p - atm.at(z - 0.5).unwrap().p) / 1.0;
            assert!(dpdz < 0.0, "{atm:?} at {z} m: dp/dz = {dpdz}");
            assert!(rel(dpdz, fd) < 1e-8, "{atm:?} at {z} m: {dpdz} against {fd}");
        }
    }
    // The offset atmospheres keep the standard pressure: their gradient is not -rho g of
    // the offset air (20 K warmer: 7 % less dense than the standard).
    let warm = Atmosphere::Earth { t_offset: 20.0 };
    let (s, dpdz) = warm.at_with_dpdz(2000.0).unwrap();
    assert!(rel(-dpdz, s.rho * warm.gravity(2000.0)) > 0.05);
}
