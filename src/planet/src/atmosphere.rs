//! Planet constants and the atmospheres the aerobot flies in (paper Section III.C, Table 1).
//!
//! Three atmospheres are built in (docs/requirements.md section 3):
//! - [`Atmosphere::Earth`]: the US Standard Atmosphere 1976 ([`us1976`], geometric
//!   altitude) with a temperature offset. Following the paper's Table 1, the offset changes
//!   the temperature only: the pressure stays standard and the density follows from the
//!   ideal gas law, `rho = p / (R (T_std + T_offset))`.
//! - [`Atmosphere::Venus`]: the VIRA low-latitude profile ([`vira`], 48-70 km, interpolated
//!   in `ln p` and `T`), with the same offset convention.
//! - [`Atmosphere::External`]: pressure and temperature measured at the aerobot's altitude at
//!   the start of a step (the FMU inputs `P_atm_in`, `T_atm_in`), carried across the step
//!   hydrostatically with a constant lapse rate, so that the adiabatic expansion of the
//!   gas during an ascent within one step is not lost.
//!
//! Every function here is pure, allocation-free and cheap: [`Atmosphere::at`] runs in the
//! ODE right-hand side. The VIRA table is a `const` array, nothing is parsed at run time.
//!
//! Hydrostatics use geopotential height `H = R z / (R + z)`, for which `g dz = g0 dH` with
//! the inverse-square gravity `g = g0 (R/(R+z))^2`. With temperature linear in `H` the
//! hydrostatic equation `dp/dz = -rho g` integrates exactly to the barometric formula
//! `p = p_b (1 + L dH/T_b)^(-g0/(R L))` (isothermal: `p_b exp(-g0 dH/(R T_b))`), which is
//! what the US 1976 standard itself does (its Eqs. 23 and 33a).

// Units are written in brackets, `[m]`, `[Pa]`: not intra-doc links.
#![allow(rustdoc::broken_intra_doc_links)]

use core::fmt;

use serde::{Deserialize, Serialize};

use crate::gas::{Gas, EARTH_AIR, VENUS_CO2_N2};
use crate::Planet;

/// Radius, surface gravity, atmospheric gas and rotation of a planet.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanetConstants {
    /// Reference radius [m] for altitude and for inverse-square gravity.
    pub radius: f64,
    /// Gravitational acceleration at `radius` [m/s2].
    pub g0: f64,
    /// The atmosphere's gas.
    pub gas: Gas,
    /// Sidereal rotation rate [rad/s], positive prograde (Venus rotates retrograde).
    pub rotation_rate: f64,
}

impl PlanetConstants {
    /// Gravitational acceleration at altitude `z` [m]: `g0 (R/(R+z))^2`.
    pub fn gravity(&self, z: f64) -> f64 {
        let s = self.radius / (self.radius + z);
        self.g0 * s * s
    }

    /// Geopotential height `H = R z / (R + z)` [m] of geometric altitude `z` [m].
    pub fn geopotential(&self, z: f64) -> f64 {
        self.radius * z / (self.radius + z)
    }

    /// Geometric altitude `z = R H / (R - H)` [m] of geopotential height `h` [m].
    pub fn geometric(&self, h: f64) -> f64 {
        self.radius * h / (self.radius - h)
    }
}

/// Earth as the US Standard Atmosphere 1976 defines it: `r0 = 6356.766 km` (the radius the
/// standard uses for geopotential and gravity, not a mean radius) and `g0 = 9.80665 m/s2`,
/// so that [`PlanetConstants::gravity`] reproduces the standard's gravity column. Rotation:
/// 7.292115e-5 rad/s (IERS).
pub const EARTH: PlanetConstants =
    PlanetConstants { radius: 6_356_766.0, g0: 9.806_65, gas: EARTH_AIR, rotation_rate: 7.292_115e-5 };

/// Venus: mean radius 6051.8 km (the VIRA altitude datum) and `g0 = 8.8693 m/s2`, the
/// least-squares fit of `g0 (R/(R+z))^2` to VIRA's gravity column over 48-70 km (largest
/// residual 0.0007 m/s2; `GM/R^2` with GM = 3.24859e14 m3/s2 gives 8.8700). Rotation:
/// retrograde, sidereal day 243.0226 d, i.e. -2.9924e-7 rad/s.
pub const VENUS: PlanetConstants = PlanetConstants {
    radius: 6_051_800.0,
    g0: 8.8693,
    gas: VENUS_CO2_N2,
    rotation_rate: -2.0 * core::f64::consts::PI / (243.0226 * 86_400.0),
};

/// The constants of a planet.
pub fn planet(p: Planet) -> PlanetConstants {
    match p {
        Planet::Earth => EARTH,
        Planet::Venus => VENUS,
    }
}

/// The atmosphere at one altitude.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AtmState {
    /// Pressure [Pa].
    pub p: f64,
    /// Temperature [K].
    pub t: f64,
    /// Density [kg/m3], always `p / (R T)` with the planet's gas.
    pub rho: f64,
    /// Temperature gradient `dT/dz` [K/m] (negative when it gets colder upwards).
    pub dtdz: f64,
    /// True when the altitude lies outside the tabulated data and the state is a
    /// documented extrapolation (VIRA below 48 km or above 70 km).
    pub extrapolated: bool,
}

/// Why an atmosphere could not be evaluated. The message names the variable and its value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AtmosphereError {
    /// An input is NaN or infinite.
    NotFinite { name: &'static str, value: f64 },
    /// An input that must be positive is not (`unit` for the message).
    NotPositive { name: &'static str, value: f64, unit: &'static str },
    /// The altitude is outside the range of a model.
    AltitudeOutOfRange { model: &'static str, z: f64, min: f64, max: f64 },
    /// The temperature at an altitude came out zero or negative (e.g. a large negative
    /// temperature offset, or a lapse rate carried too far).
    TemperatureNotPositive { z: f64, t: f64 },
}

/// Numbers in messages: plain decimals where readable, scientific otherwise.
struct Num(f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let a = self.0.abs();
        if self.0 == 0.0 || (1e-3..1e9).contains(&a) || !self.0.is_finite() {
            write!(f, "{}", self.0)
        } else {
            write!(f, "{:e}", self.0)
        }
    }
}

impl fmt::Display for AtmosphereError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            AtmosphereError::NotFinite { name, value } => {
                write!(f, "{name} = {} is not a finite number", Num(value))
            }
            AtmosphereError::NotPositive { name, value, unit } => {
                write!(f, "{name} = {} {unit} must be positive", Num(value))
            }
            AtmosphereError::AltitudeOutOfRange { model, z, min, max } => {
                if z > max {
                    write!(
                        f,
                        "altitude {} m is above the {model} model's {} km limit",
                        Num(z),
                        Num(max / 1e3)
                    )
                } else {
                    write!(
                        f,
                        "altitude {} m is below the {model} model's {} km limit",
                        Num(z),
                        Num(min / 1e3)
                    )
                }
            }
            AtmosphereError::TemperatureNotPositive { z, t } => {
                write!(f, "atmospheric temperature {} K at altitude {} m is not positive", Num(t), Num(z))
            }
        }
    }
}

impl std::error::Error for AtmosphereError {}

fn finite(name: &'static str, value: f64) -> Result<f64, AtmosphereError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(AtmosphereError::NotFinite { name, value })
    }
}

/// A finite altitude within `[min, max]` of `model`.
fn within(model: &'static str, z: f64, min: f64, max: f64) -> Result<(), AtmosphereError> {
    finite("altitude z", z)?;
    if (min..=max).contains(&z) {
        Ok(())
    } else {
        Err(AtmosphereError::AltitudeOutOfRange { model, z, min, max })
    }
}

fn positive(name: &'static str, value: f64, unit: &'static str) -> Result<f64, AtmosphereError> {
    finite(name, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(AtmosphereError::NotPositive { name, value, unit })
    }
}

/// Exact hydrostatic pressure and temperature `dh` of geopotential height above a base
/// `(p_b, t_b)`, for temperature `t_b + lapse dh` and constant gravity `g` along `h`.
///
/// `p = p_b exp(-(g/(R L)) ln(1 + L dh/t_b))`: the barometric formula written with `ln_1p`
/// so that it stays accurate as `L -> 0`, where it tends to the isothermal
/// `p_b exp(-g dh/(R t_b))` (used below |L dh/t_b| = 1e-10, where the two differ by less
/// than 1e-10 relative in the exponent). The caller guarantees `t_b + lapse dh > 0`.
fn barometric(p_b: f64, t_b: f64, lapse: f64, dh: f64, g: f64, r: f64) -> (f64, f64) {
    let x = lapse * dh / t_b;
    let t = t_b + lapse * dh;
    let p = if x.abs() < 1e-10 {
        p_b * (-g * dh / (r * t_b)).exp()
    } else {
        p_b * (-(g / (r * lapse)) * x.ln_1p()).exp()
    };
    (p, t)
}

// ---------------------------------------------------------------------------------------
// US Standard Atmosphere 1976
// ---------------------------------------------------------------------------------------

/// Lowest geometric altitude of the US 1976 standard [m] (it defines the first layer down
/// to -5 km).
pub const US1976_Z_MIN: f64 = -5_000.0;
/// Highest geometric altitude of the lower US 1976 model [m] (86 km, where the standard
/// switches from the geopotential layers to its upper-atmosphere model).
pub const US1976_Z_MAX: f64 = 86_000.0;

/// Base geopotential heights of the seven layers [m'] (US 1976 Table 4).
const US_H_B: [f64; 7] = [0.0, 11_000.0, 20_000.0, 32_000.0, 47_000.0, 51_000.0, 71_000.0];
/// Molecular-scale temperature gradients dT/dH of the layers [K/m'] (US 1976 Table 4).
const US_L_B: [f64; 7] = [-6.5e-3, 0.0, 1.0e-3, 2.8e-3, 0.0, -2.8e-3, -2.0e-3];
/// Base temperatures [K]: 288.15 K at sea level, then `T_b + L_b dH` layer by layer.
const US_T_B: [f64; 7] = [288.15, 216.65, 216.65, 228.65, 270.65, 270.65, 214.65];
/// Base pressures [Pa]: 101325 Pa at sea level, then the exact barometric formula carried
/// layer by layer (computed once in double precision from the constants above; the
/// standard tabulates them rounded: 22632.06, 5474.889, 868.0187, 110.9063, 66.93887,
/// 3.956420 Pa). tests/physics/atmosphere.rs recomputes them.
const US_P_B: [f64; 7] = [
    101_325.0,
    22_632.063_973_462_92,
    5_474.888_669_677_776,
    868.018_684_755_228_6,
    110.906_305_554_966,
    66.938_873_118_687_34,
    3.956_420_428_040_731,
];

/// US Standard Atmosphere 1976 (NOAA-S/T 76-1562) at geometric altitude `z` [m],
/// -5 km to 86 km.
///
/// Converts to geopotential height with `r0 = 6356.766 km`, finds the layer and applies the
/// exact barometric formula of the layer (Eqs. 23, 33a/b of the standard). The returned
/// temperature is the molecular-scale temperature `T_M`, which is the kinetic temperature
/// below 80 km and exceeds it by at most 0.042% up to 86 km (the standard's M/M0 ratio);
/// the density `p / (R T_M)` is exactly the standard's density at all altitudes.
pub fn us1976(z: f64) -> Result<AtmState, AtmosphereError> {
    us1976_with_dpdz(z).map(|(s, _)| s)
}

/// [`us1976`] and the derivative `dp/dz` [Pa/m] of its pressure: `dp/dH = -p g0/(R T)`
/// in the layer (the barometric formula solves it), `dH/dz = (r0/(r0+z))^2`, so
/// `dp/dz = -p g(z)/(R T)` with the standard's own temperature.
#[inline]
fn us1976_with_dpdz(z: f64) -> Result<(AtmState, f64), AtmosphereError> {
    within("US 1976", z, US1976_Z_MIN, US1976_Z_MAX)?;
    let h = EARTH.geopotential(z);
    // Last layer whose base is at or below h (layer 0 also covers -5..0 km).
    let i = US_H_B.partition_point(|&hb| hb <= h).saturating_sub(1);
    let r = EARTH_AIR.r_specific;
    let (p, t) = barometric(US_P_B[i], US_T_B[i], US_L_B[i], h - US_H_B[i], EARTH.g0, r);
    let s = EARTH.radius / (EARTH.radius + z);
    let state = AtmState {
        p,
        t,
        rho: p / (r * t),
        // dT/dz = dT/dH dH/dz, dH/dz = (r0/(r0+z))^2.
        dtdz: US_L_B[i] * s * s,
        extrapolated: false,
    };
    Ok((state, hydrostatic_dpdz(&EARTH, &state, z)))
}

/// `dp/dz = -rho g(z)` [Pa/m] of a hydrostatic state at altitude `z` [m].
fn hydrostatic_dpdz(pc: &PlanetConstants, s: &AtmState, z: f64) -> f64 {
    -s.rho * pc.gravity(z)
}

// ---------------------------------------------------------------------------------------
// VIRA (Venus International Reference Atmosphere)
// ---------------------------------------------------------------------------------------

/// One level of the VIRA table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViraLevel {
    /// Altitude above the mean radius 6051.8 km [m].
    pub z: f64,
    /// Temperature [K].
    pub t: f64,
    /// Pressure [Pa].
    pub p: f64,
    /// Tabulated density [kg/m3]; includes real-gas compressibility (Z = 0.997-0.9996),
    /// so it exceeds the ideal-gas `p/(R T)` used by the model by 0.04-0.3%.
    pub rho: f64,
    /// Gravitational acceleration [m/s2].
    pub g: f64,
}

const fn lvl(z_km: f64, t: f64, p: f64, rho: f64, g: f64) -> ViraLevel {
    ViraLevel { z: z_km * 1e3, t, p, rho, g }
}

/// VIRA low-latitude (< 30 deg) profile, 48-70 km: Seiff et al. (1985), "Models of the
/// structure of the atmosphere of Venus from the surface to 100 kilometers altitude",
/// Adv. Space Res. 5(11):3-58, as copied in the project's `data/vira-low-latitude.csv`.
/// VIRA has no levels at 61, 63, 65, 67 and 69 km.
pub const VIRA_LOW_LATITUDE: [ViraLevel; 18] = [
    lvl(48.0, 366.4, 137_500.0, 1.967, 8.730),
    lvl(49.0, 358.6, 121_300.0, 1.773, 8.728),
    lvl(50.0, 350.5, 106_600.0, 1.594, 8.725),
    lvl(51.0, 342.0, 93_470.0, 1.432, 8.722),
    lvl(52.0, 333.3, 81_670.0, 1.284, 8.719),
    lvl(53.0, 323.0, 71_090.0, 1.153, 8.716),
    lvl(54.0, 312.8, 61_600.0, 1.032, 8.713),
    lvl(55.0, 302.3, 53_140.0, 0.9207, 8.710),
    lvl(56.0, 291.8, 45_590.0, 0.8183, 8.708),
    lvl(57.0, 282.5, 38_910.0, 0.7212, 8.705),
    lvl(58.0, 275.2, 33_060.0, 0.6289, 8.702),
    lvl(59.0, 268.7, 27_960.0, 0.5448, 8.699),
    lvl(60.0, 262.8, 23_570.0, 0.4694, 8.696),
    lvl(62.0, 254.5, 16_590.0, 0.3411, 8.690),
    lvl(64.0, 247.5, 11_560.0, 0.2443, 8.684),
    lvl(66.0, 241.0, 7_970.0, 0.1729, 8.679),
    lvl(68.0, 235.4, 5_447.0, 0.1210, 8.673),
    lvl(70.0, 229.8, 3_690.0, 0.08393, 8.667),
];

/// Lowest altitude of the VIRA extrapolation [m] (the surface).
pub const VIRA_Z_MIN: f64 = 0.0;
/// Highest altitude of the VIRA extrapolation [m] (VIRA's own upper limit).
pub const VIRA_Z_MAX: f64 = 100_000.0;

/// Venus atmosphere (VIRA low latitude) at altitude `z` [m] above the mean radius.
///
/// Inside the table (48-70 km), `ln p` and `T` are interpolated linearly in altitude, as
/// VIRA's authors recommend for its level spacing; the table levels are reproduced
/// exactly. The density is the ideal-gas `p/(R T)` with R = 191.4 J/(kg K), consistent
/// with the model's buoyancy and the paper's Table 1.
///
/// Outside the table, down to the surface and up to 100 km, the profile is extrapolated
/// so that a balloon that sinks or overshoots does not stop the simulation: the
/// temperature continues with the end segment's lapse rate (-7.8 K/km below 48 km,
/// -2.8 K/km above 70 km) and the pressure follows hydrostatically from the end level
/// (exact barometric formula in the local geopotential height, gravity of [`VENUS`]).
/// Such states have `extrapolated = true`; below 0 or above 100 km this is an error.
/// (Extrapolated temperatures run warm below 48 km: 428.9 K at 40 km, 11 K above VIRA's 417.6 K.)
pub fn vira(z: f64) -> Result<AtmState, AtmosphereError> {
    vira_with_dpdz(z).map(|(s, _)| s)
}

/// [`vira`] and the derivative `dp/dz` [Pa/m] of its pressure: in the table that of the
/// `ln p` interpolation, `p ln(p_b/p_a)/(z_b - z_a)`; outside it the hydrostatic `-rho g`.
#[inline]
fn vira_with_dpdz(z: f64) -> Result<(AtmState, f64), AtmosphereError> {
    within("VIRA (with extrapolation)", z, VIRA_Z_MIN, VIRA_Z_MAX)?;
    let tab = &VIRA_LOW_LATITUDE;
    let n = tab.len();
    let r = VENUS_CO2_N2.r_specific;
    let extrapolated = |end, next| {
        let s = vira_extrapolate(end, next, z);
        (s, hydrostatic_dpdz(&VENUS, &s, z))
    };
    if z < tab[0].z {
        return Ok(extrapolated(&tab[0], &tab[1]));
    }
    if z >= tab[n - 1].z {
        // z = 70 km exactly lands here with dz = 0 and reproduces the level exactly.
        return Ok(extrapolated(&tab[n - 1], &tab[n - 2]));
    }
    let i = tab.partition_point(|l| l.z <= z) - 1;
    let (a, b) = (&tab[i], &tab[i + 1]);
    let w = (z - a.z) / (b.z - a.z);
    let dtdz = (b.t - a.t) / (b.z - a.z);
    let t = a.t + w * (b.t - a.t);
    let ln_ratio = (b.p / a.p).ln();
    let p = a.p * (w * ln_ratio).exp();
    Ok((AtmState { p, t, rho: p / (r * t), dtdz, extrapolated: false }, p * ln_ratio / (b.z - a.z)))
}

/// Hydrostatic extrapolation from the end level `end` with the lapse rate of the segment
/// `end`-`next`.
fn vira_extrapolate(end: &ViraLevel, next: &ViraLevel, z: f64) -> AtmState {
    let lapse = (next.t - end.t) / (next.z - end.z);
    let (p, t, dtdz) = hydrostatic_from(&VENUS, end.z, end.p, end.t, lapse, z);
    AtmState { p, t, rho: p / (VENUS_CO2_N2.r_specific * t), dtdz, extrapolated: z != end.z }
}

/// Pressure, temperature and dT/dz at `z` from a reference `(z_ref, p_ref, t_ref)`, with
/// temperature linear at rate `lapse` [K/m] in the local geopotential height
/// `H' = (R + z_ref)(z - z_ref)/(R + z)` (gravity `g(z_ref)` along `H'`). `H'` equals
/// `z - z_ref` to second order: `dT/dz = lapse` at `z_ref`, and the temperature differs
/// from `t_ref + lapse (z - z_ref)` by `lapse (z - z_ref)^2/(R + z)` (1e-3 K over 1 km on
/// Earth at -6.5 K/km). In exchange `dp/dz = -rho g(z)` holds exactly, and the closed form has no
/// singular lapse rate. The caller checks that the returned temperature is positive.
fn hydrostatic_from(
    pc: &PlanetConstants,
    z_ref: f64,
    p_ref: f64,
    t_ref: f64,
    lapse: f64,
    z: f64,
) -> (f64, f64, f64) {
    let r_ref = pc.radius + z_ref;
    let s = r_ref / (pc.radius + z);
    let dh = (z - z_ref) * s;
    let (p, t) = if t_ref + lapse * dh > 0.0 {
        barometric(p_ref, t_ref, lapse, dh, pc.gravity(z_ref), pc.gas.r_specific)
    } else {
        (f64::NAN, t_ref + lapse * dh)
    };
    (p, t, lapse * s * s)
}

// ---------------------------------------------------------------------------------------
// The atmosphere used by the model
// ---------------------------------------------------------------------------------------

/// How far from `z_ref` the external atmosphere may be evaluated [m]. It is a local model
/// for one communication step; a trial altitude farther away than this is an error.
pub const EXTERNAL_MAX_DISTANCE: f64 = 50_000.0;

/// The atmosphere the model flies in, chosen from the parameters (and, for `External`,
/// refreshed from the inputs at every step). Evaluated in the ODE right-hand side.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Atmosphere {
    /// US Standard Atmosphere 1976 pressure, temperature `T_std + t_offset` [K], ideal-gas
    /// density (paper Table 1 uses t_offset = +20 K).
    Earth { t_offset: f64 },
    /// VIRA low-latitude pressure, temperature `T_VIRA + t_offset` [K], ideal-gas density.
    Venus { t_offset: f64 },
    /// Pressure `p_ref` [Pa] and temperature `t_ref` [K] at altitude `z_ref` [m], carried
    /// hydrostatically with temperature gradient `lapse = dT/dz` [K/m] (negative when it
    /// gets colder upwards; -0.0065 in the standard troposphere) in the gas and gravity of
    /// `planet` (see [`Atmosphere::at`]).
    External { z_ref: f64, p_ref: f64, t_ref: f64, lapse: f64, planet: Planet },
}

impl Atmosphere {
    /// The built-in atmosphere of `planet` with temperature offset `t_offset` [K].
    pub fn built_in(planet: Planet, t_offset: f64) -> Self {
        match planet {
            Planet::Earth => Atmosphere::Earth { t_offset },
            Planet::Venus => Atmosphere::Venus { t_offset },
        }
    }

    /// An external atmosphere, with its inputs checked (names as in the FMU interface).
    pub fn external(
        planet: Planet,
        z_ref: f64,
        p_ref: f64,
        t_ref: f64,
        lapse: f64,
    ) -> Result<Self, AtmosphereError> {
        let a = Atmosphere::External { z_ref, p_ref, t_ref, lapse, planet };
        a.validate()?;
        Ok(a)
    }

    /// Checks the atmosphere's own numbers (offsets and external inputs).
    pub fn validate(&self) -> Result<(), AtmosphereError> {
        match *self {
            Atmosphere::Earth { t_offset } | Atmosphere::Venus { t_offset } => {
                finite("T_offset", t_offset)?;
            }
            Atmosphere::External { z_ref, p_ref, t_ref, lapse, .. } => {
                finite("reference altitude z_ref", z_ref)?;
                positive("P_atm_in", p_ref, "Pa")?;
                positive("T_atm_in", t_ref, "K")?;
                finite("lapse rate dT/dz", lapse)?;
            }
        }
        Ok(())
    }

    /// The altitudes [m] at which [`Atmosphere::at`] answers, ends included: US 1976's
    /// -5..86 km, VIRA's extrapolation 0..100 km, `z_ref` +- 50 km for the external one.
    pub fn altitude_range(&self) -> (f64, f64) {
        match *self {
            Atmosphere::Earth { .. } => (US1976_Z_MIN, US1976_Z_MAX),
            Atmosphere::Venus { .. } => (VIRA_Z_MIN, VIRA_Z_MAX),
            Atmosphere::External { z_ref, .. } => {
                (z_ref - EXTERNAL_MAX_DISTANCE, z_ref + EXTERNAL_MAX_DISTANCE)
            }
        }
    }

    /// Which planet this atmosphere belongs to.
    pub fn planet(&self) -> Planet {
        match *self {
            Atmosphere::Earth { .. } => Planet::Earth,
            Atmosphere::Venus { .. } => Planet::Venus,
            Atmosphere::External { planet, .. } => planet,
        }
    }

    /// The planet's constants.
    pub fn constants(&self) -> PlanetConstants {
        planet(self.planet())
    }

    /// The atmosphere's gas.
    pub fn gas(&self) -> Gas {
        self.constants().gas
    }

    /// Gravitational acceleration at altitude `z` [m/s2].
    pub fn gravity(&self, z: f64) -> f64 {
        self.constants().gravity(z)
    }

    /// The atmosphere at altitude `z` [m].
    ///
    /// `External`: `p = p_ref`, `T = t_ref` at `z_ref`; elsewhere the exact solution of
    /// `dp/dz = -p g(z)/(R T)` with `T` linear at rate `lapse` (in the local geopotential
    /// height, which equals `z - z_ref` to second order; see the module notes), and the
    /// isothermal exponential when the lapse term is negligible. Valid within
    /// [`EXTERNAL_MAX_DISTANCE`] of `z_ref`.
    pub fn at(&self, z: f64) -> Result<AtmState, AtmosphereError> {
        self.at_with_dpdz(z).map(|(s, _)| s)
    }

    /// [`Atmosphere::at`] and the derivative `dp/dz` [Pa/m] of its pressure profile, in
    /// closed form (the boundary work of Eqs. 13, 15 needs `dP_atm/dt = dp/dz v_z`). The
    /// offset atmospheres keep the standard pressure, so theirs is the standard's gradient
    /// (`-p g/(R T_std)`, or VIRA's `ln p` interpolation); the external one's is `-rho g(z)`.
    #[inline]
    pub fn at_with_dpdz(&self, z: f64) -> Result<(AtmState, f64), AtmosphereError> {
        self.validate()?;
        finite("altitude z", z)?;
        let offset_keeping =
            |(s, dpdz): (AtmState, f64), t_offset, gas| Ok((offset(s, t_offset, gas, z)?, dpdz));
        match *self {
            Atmosphere::Earth { t_offset } => offset_keeping(us1976_with_dpdz(z)?, t_offset, &EARTH_AIR),
            Atmosphere::Venus { t_offset } => offset_keeping(vira_with_dpdz(z)?, t_offset, &VENUS_CO2_N2),
            Atmosphere::External { z_ref, p_ref, t_ref, lapse, planet: pl } => {
                if (z - z_ref).abs() > EXTERNAL_MAX_DISTANCE {
                    return Err(AtmosphereError::AltitudeOutOfRange {
                        model: "external atmosphere (z_ref +- 50 km)",
                        z,
                        min: z_ref - EXTERNAL_MAX_DISTANCE,
                        max: z_ref + EXTERNAL_MAX_DISTANCE,
                    });
                }
                let pc = planet(pl);
                let (p, t, dtdz) = hydrostatic_from(&pc, z_ref, p_ref, t_ref, lapse, z);
                if t <= 0.0 {
                    return Err(AtmosphereError::TemperatureNotPositive { z, t });
                }
                let state = AtmState { p, t, rho: p / (pc.gas.r_specific * t), dtdz, extrapolated: false };
                Ok((state, hydrostatic_dpdz(&pc, &state, z)))
            }
        }
    }
}

/// Table 1 convention: standard pressure, offset temperature, ideal-gas density.
fn offset(s: AtmState, t_offset: f64, gas: &Gas, z: f64) -> Result<AtmState, AtmosphereError> {
    let t = s.t + t_offset;
    if t <= 0.0 {
        return Err(AtmosphereError::TemperatureNotPositive { z, t });
    }
    Ok(AtmState { t, rho: gas.density(s.p, t), ..s })
}
