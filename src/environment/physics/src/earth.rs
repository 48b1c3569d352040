//! Earth: clear-sky shortwave, clear-sky longwave, the ground, the wind profile.
//!
//! Every coefficient is listed with its source in docs/environment.md.

use planet::SIGMA;

/// Meinel and Meinel (1976) "Applied Solar Energy" beam model: the extraterrestrial
/// constant they fitted with [W/m2].
pub const MEINEL_S0: f64 = 1353.0;
/// Meinel's clear-air transmittance per air mass and its exponent (I = S0 0.7^(AM^0.678)).
pub const MEINEL_TAU: f64 = 0.7;
pub const MEINEL_EXP: f64 = 0.678;
/// Sea-level standard pressure [Pa]: the reference of the absolute air mass.
pub const P0: f64 = 101_325.0;
/// Diffuse sky irradiance as a fraction of the beam (the common clear-sky rule of
/// thumb that goes with the Meinel model: global ~ 1.1 x beam; approximation).
pub const DIFFUSE_FRACTION: f64 = 0.1;
/// Brutsaert (1975) clear-sky emissivity `1.24 (e/T)^(1/7)`, e in hPa, T in K.
pub const BRUTSAERT_A: f64 = 1.24;
pub const BRUTSAERT_EXP: f64 = 1.0 / 7.0;

/// Kasten and Young (1989) relative optical air mass for the (geometric) zenith angle
/// `zenith` [rad]; finite up to the horizon (about 38 at 90 deg).
pub fn air_mass(zenith: f64) -> f64 {
    let zd = zenith.to_degrees().min(90.0);
    1.0 / (zenith.cos().max(0.0) + 0.505_72 * (96.079_95 - zd).powf(-1.6364))
}

/// Direct-beam irradiance normal to the beam [W/m2] under an air column of pressure `p`
/// [Pa], scaled by the Earth-sun distance `r_au`: Meinel's beam formula evaluated at the
/// absolute air mass `AM_rel p / p0` (Kasten and Young 1989 define the absolute air mass
/// so). Zero with the sun at or below the horizon. (Laue's additive altitude term, the
/// other common correction, does not fade with air mass: it gives 709 W/m2 at 3.8 km
/// with the sun on the horizon; docs/environment.md.)
pub fn beam(zenith: f64, p: f64, r_au: f64) -> f64 {
    if zenith.cos() <= 0.0 {
        return 0.0;
    }
    let s = MEINEL_S0 / (r_au * r_au);
    let am = air_mass(zenith) * (p / P0).max(0.0);
    s * MEINEL_TAU.powf(am.powf(MEINEL_EXP))
}

/// Diffuse sky shortwave on a horizontal surface [W/m2] for a beam `beam` [W/m2] at the
/// zenith angle `zenith` (approximation: a fixed fraction of the horizontal beam).
pub fn diffuse_horizontal(beam: f64, zenith: f64) -> f64 {
    DIFFUSE_FRACTION * beam * zenith.cos().max(0.0)
}

/// Saturation vapour pressure over water [hPa] at `t` [K] (Magnus form, coefficients of
/// Alduchov and Eskridge 1996).
pub fn saturation_vapour_pressure_hpa(t: f64) -> f64 {
    let c = t - 273.15;
    6.1094 * (17.625 * c / (c + 243.04)).exp()
}

/// Clear-sky emissivity of the air column above a level with air temperature `t` [K] and
/// water vapour pressure `e_hpa` [hPa] (Brutsaert 1975).
pub fn brutsaert_emissivity(e_hpa: f64, t: f64) -> f64 {
    BRUTSAERT_A * (e_hpa.max(0.0) / t).powf(BRUTSAERT_EXP)
}

/// Clear-sky downwelling longwave [W/m2] at a level with air temperature `t` [K] and
/// vapour pressure `e_hpa` [hPa]: `eps_Brutsaert sigma T^4`.
pub fn longwave_down(e_hpa: f64, t: f64) -> f64 {
    brutsaert_emissivity(e_hpa, t) * SIGMA * t.powi(4)
}

/// Parton and Logan (1981) fit for the 150-cm air temperature (their Denver parameters):
/// the lag of the maximum after solar noon [h] ...
pub const PL_A: f64 = 1.86;
/// ... the night-time decay coefficient ...
pub const PL_B: f64 = 2.20;
/// ... and the lag of the minimum after sunrise [h] (negative: just before sunrise).
pub const PL_C: f64 = -0.17;

/// Sunrise and sunset in local (apparent) solar time [h] for latitude `lat_deg` and solar
/// declination `declination` [rad]: the hour angle of the geometric horizon,
/// `cos H0 = -tan(lat) tan(decl)`, clamped for polar day and night.
pub fn sunrise_sunset(lat_deg: f64, declination: f64) -> (f64, f64) {
    let c = -(lat_deg.to_radians().tan() * declination.tan());
    let h0 = c.clamp(-1.0, 1.0).acos().to_degrees() / 15.0;
    (12.0 - h0, 12.0 + h0)
}

/// Hours from `from` forward to `lst` on the 24-h clock, in [0, 24).
fn hours_since(lst: f64, from: f64) -> f64 {
    (lst - from).rem_euclid(24.0)
}

/// Screen-level air temperature [K] at local solar time `lst` [h] for the day's maximum
/// `t_max` and minimum `t_min` [K] (Parton and Logan 1981): a truncated sine from the
/// minimum (at `sunrise + PL_C`) through the day, `T_min + (T_max - T_min) sin(pi m/(D +
/// 2 PL_A))` with m the hours since the minimum and D the day length, then an
/// exponential decay through the night from the sunset value. The decay is normalized so
/// that it reaches `t_min` at the next minimum (continuity; Parton and Logan's own form
/// stops `e^-b (T_sunset - T_min)` above it, docs/environment.md).
pub fn parton_logan(t_max: f64, t_min: f64, lst: f64, sunrise: f64, sunset: f64) -> f64 {
    let day = sunset - sunrise;
    let t_low = sunrise + PL_C;
    let sine = |m: f64| t_min + (t_max - t_min) * (std::f64::consts::PI * m / (day + 2.0 * PL_A)).sin();
    let m = hours_since(lst, t_low);
    let m_sunset = sunset - t_low;
    if m <= m_sunset {
        return sine(m);
    }
    // Night: n hours after sunset, of the z hours from sunset to the next minimum.
    let t_sunset = sine(m_sunset);
    let n = m - m_sunset;
    let z = 24.0 - m_sunset;
    let e = (-PL_B).exp();
    (t_min - t_sunset * e + (t_sunset - t_min) * (-PL_B * n / z).exp()) / (1.0 - e)
}

/// Ground skin temperature [K] at local solar time `lst` [h] (the diurnal temperature
/// cycle model of Göttsche and Olesen 2001, its form without the residual term): a cosine
/// from `t_min` at sunrise to `t_max` at `peak` [h], `T_min + (T_max - T_min) cos(pi (t -
/// peak)/w)` with the half-period `w = 2 (peak - sunrise)`, then from sunset on an
/// exponential decay towards `t_min` whose time constant `k = (w/pi)/tan(pi (sunset -
/// peak)/w)` continues the cosine's slope (their continuity condition). The decay's start
/// at sunset is this crate's choice (their fitted start time; docs/environment.md).
pub fn ground_temperature(t_max: f64, t_min: f64, peak: f64, lst: f64, sunrise: f64, sunset: f64) -> f64 {
    let pi = std::f64::consts::PI;
    let w = 2.0 * (peak - sunrise).max(1e-3);
    let m = hours_since(lst, sunrise);
    // The cosine reaches zero again w hours after sunrise: the decay starts before that.
    let m_start = (sunset - sunrise).min(w - 1.0 / 60.0);
    let amp = t_max - t_min;
    let x0 = pi * (m_start - (peak - sunrise)) / w;
    if m <= m_start {
        return t_min + amp * (pi * (m - (peak - sunrise)) / w).cos();
    }
    let c0 = x0.cos();
    let tan = x0.tan();
    if !(tan > 1e-9) || c0 <= 0.0 {
        return t_min + amp * c0.max(0.0);
    }
    let k = w / pi / tan;
    t_min + amp * c0 * (-(m - m_start) / k).exp()
}

/// The air at one height over the ground: the free atmosphere modified by the boundary
/// layer of the day (a dry-adiabatic mixed layer, Holzworth 1964) or of the night (a
/// surface inversion of fixed depth). All temperatures in K, heights in m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundaryLayer {
    /// Ground elevation [m].
    pub z_ground: f64,
    /// Screen-level air temperature now [K].
    pub t_surface: f64,
    /// The free atmosphere's temperature at the ground [K] and its gradient there [K/m].
    pub t_free_ground: f64,
    pub dtdz_free: f64,
    /// Depth of the surface inversion [m].
    pub inversion_depth: f64,
    /// Dry-adiabatic lapse rate g/c_p [K/m].
    pub adiabatic: f64,
}

impl BoundaryLayer {
    /// How much warmer the surface air is than the free atmosphere at the ground [K]
    /// (negative: an inversion).
    pub fn excess(&self) -> f64 {
        self.t_surface - self.t_free_ground
    }

    /// Top of the layer the boundary layer changes [m]: by day where the dry adiabat from
    /// the surface air meets the free atmosphere (Holzworth's mixing height; the free
    /// atmosphere taken linear over the layer), by night the inversion's top.
    pub fn top(&self) -> f64 {
        let x = self.excess();
        if x > 0.0 {
            let closing = self.adiabatic + self.dtdz_free;
            if closing > 0.0 {
                self.z_ground + x / closing
            } else {
                f64::INFINITY
            }
        } else {
            self.z_ground + self.inversion_depth
        }
    }

    /// Temperature [K] and its gradient [K/m] at `z`, where the free atmosphere has
    /// `t_free` and `dtdz_free`: `max(T_free, T_s - g/c_p (z - z_g))` plus, when the
    /// surface air is colder than the free air, the deficit tapering linearly to zero at
    /// the inversion's top.
    pub fn temperature(&self, z: f64, t_free: f64, dtdz_free: f64) -> (f64, f64) {
        let dz = z - self.z_ground;
        let x = self.excess();
        if x > 0.0 {
            let mixed = self.t_surface - self.adiabatic * dz;
            if mixed > t_free {
                return (mixed, -self.adiabatic);
            }
            return (t_free, dtdz_free);
        }
        let h = self.inversion_depth;
        if h > 0.0 && dz < h {
            (t_free + x * (1.0 - dz / h), dtdz_free - x / h)
        } else {
            (t_free, dtdz_free)
        }
    }

    /// `ln(p/p_free)` at `z` for hydrostatic air whose pressure above the layer's top is
    /// the free atmosphere's: `(g/R) int_z^top (1/T - 1/T_free) dz'`, exact for the
    /// piecewise-linear profiles (both temperatures linear on [z, top]). `t`, `t_free` at
    /// `z`; `t_top` is the free temperature at the top; `g` and `r` the gravity and the
    /// air's gas constant.
    pub fn log_pressure_ratio(&self, z: f64, t: f64, t_free: f64, t_top: f64, g: f64, r: f64) -> f64 {
        let top = self.top();
        if !(z < top) || !top.is_finite() {
            return 0.0;
        }
        g / r * (inverse_integral(z, top, t, t_top) - inverse_integral(z, top, t_free, t_top))
    }
}

/// `int_a^b dz / T` for T linear from `ta` at `a` to `tb` at `b`.
pub fn inverse_integral(a: f64, b: f64, ta: f64, tb: f64) -> f64 {
    let d = tb - ta;
    if d.abs() <= 1e-9 * ta.abs() {
        2.0 * (b - a) / (ta + tb)
    } else {
        (b - a) * (tb / ta).ln() / d
    }
}

/// Upwelling longwave from a grey ground [W/m2]: its emission at skin temperature `t_g`
/// with emissivity `eps_g`, plus the reflected part of the sky's `e_down_ground`.
pub fn longwave_up(eps_g: f64, t_g: f64, e_down_ground: f64) -> f64 {
    eps_g * SIGMA * t_g.powi(4) + (1.0 - eps_g) * e_down_ground
}

/// Upwelling longwave at a height above the ground [W/m2]: the ground's `e_up_ground`
/// through the air layer between, as a grey slab at its mean temperature `t_layer`
/// (docs/environment.md, "Longwave"). The slab's emissivity is the one the downwelling
/// model implies: the ground sees the sky's flux at the aerobot's level `e_down_z`
/// through the slab, plus the slab's own emission, `e_down_ground = eps sigma T^4 + (1 -
/// eps) e_down_z`, so `eps = (e_down_ground - e_down_z)/(sigma T^4 - e_down_z)`, in 0..1.
/// The slab passes `(1 - eps)` of the ground's flux up and emits `eps sigma T^4`.
pub fn longwave_up_through_layer(e_up_ground: f64, e_down_ground: f64, e_down_z: f64, t_layer: f64) -> f64 {
    let b = SIGMA * t_layer.powi(4);
    let eps = if b > e_down_z { ((e_down_ground - e_down_z) / (b - e_down_z)).clamp(0.0, 1.0) } else { 0.0 };
    (1.0 - eps) * e_up_ground + eps * b
}

/// Power-law wind profile factor `((z - z_ground)/z_ref)^alpha` (Hellmann); 1 for
/// `alpha = 0` at every height (the constant default), 0 at and below the ground
/// otherwise.
pub fn wind_profile_factor(z: f64, z_ground: f64, z_ref: f64, alpha: f64) -> f64 {
    if alpha == 0.0 {
        return 1.0;
    }
    let h = z - z_ground;
    if h <= 0.0 {
        0.0
    } else {
        (h / z_ref).powf(alpha)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn air_mass_is_the_secant_overhead_and_finite_at_the_horizon() {
        assert!((air_mass(0.0) - 1.0).abs() < 1e-3);
        let am60 = air_mass(60f64.to_radians());
        assert!((am60 - 2.0).abs() < 0.01, "{am60}");
        // The formula at 90 deg: 1 / (0.50572 x 6.07995^-1.6364) = 37.92 (Kasten and
        // Young's integrated table value is 38.09).
        let am90 = air_mass(std::f64::consts::FRAC_PI_2);
        assert!((am90 - 37.92).abs() < 0.01, "{am90}");
    }

    #[test]
    fn meinel_beam_closed_form() {
        // Overhead sun at sea level, 1 AU: 1353 x 0.7^1 = 947.1 W/m2.
        assert!((beam(0.0, P0, 1.0) - 947.1).abs() < 0.5);
        // Under 0.75 atm: 1353 x 0.7^(0.75^0.678) = 1353 x 0.7^0.8228 = 1008.9 W/m2.
        assert!((beam(0.0, 0.75 * P0, 1.0) - 1008.9).abs() < 0.5);
        // More at altitude, less with a low sun, nothing below the horizon, and never more
        // than the top of the atmosphere.
        assert!(beam(0.0, 0.75 * P0, 1.0) > beam(0.0, P0, 1.0));
        assert!(beam(70f64.to_radians(), P0, 1.0) < beam(0.0, P0, 1.0));
        assert_eq!(beam(91f64.to_radians(), 0.75 * P0, 1.0), 0.0);
        assert!(beam(0.0, 0.0, 1.0) <= MEINEL_S0);
        // With the sun on the horizon at 3.8 km (0.63 atm) the beam is small.
        assert!(beam(89.9f64.to_radians(), 0.63 * P0, 1.0) < 100.0);
    }

    #[test]
    fn brutsaert_and_magnus_reference_values() {
        // Magnus at 0 C: 6.1094 hPa; at 20 C about 23.4 hPa (WMO table 23.37).
        assert!((saturation_vapour_pressure_hpa(273.15) - 6.1094).abs() < 1e-9);
        assert!((saturation_vapour_pressure_hpa(293.15) - 23.37).abs() < 0.1);
        // Brutsaert 1975 at e = 10 hPa, T = 288 K: 1.24 (10/288)^(1/7) = 0.7673.
        assert!((brutsaert_emissivity(10.0, 288.0) - 0.7673).abs() < 1e-3);
    }

    #[test]
    fn sunrise_and_sunset_closed_form() {
        // Equinox: 6 h and 18 h at any latitude.
        let (r, s) = sunrise_sunset(40.0, 0.0);
        assert!((r - 6.0).abs() < 1e-12 && (s - 18.0).abs() < 1e-12);
        // 40.87 N, declination 21.26 deg: cos H0 = -tan(40.87) tan(21.26) = -0.3367,
        // H0 = 109.68 deg = 7.312 h.
        let (r, s) = sunrise_sunset(40.87, 21.26f64.to_radians());
        assert!((s - r - 2.0 * 7.312).abs() < 0.01, "{r} {s}");
        // Polar day and night.
        assert_eq!(sunrise_sunset(80.0, 21f64.to_radians()), (0.0, 24.0));
        assert_eq!(sunrise_sunset(-80.0, 21f64.to_radians()), (12.0, 12.0));
    }

    #[test]
    fn parton_logan_closed_form() {
        let (tx, tn, rise, set) = (306.6, 284.3, 4.7, 19.3);
        let day = set - rise;
        // The minimum at sunrise + c, the maximum pi/2 into the sine: at t_low + (D + 2a)/2,
        // i.e. a hours after the middle of the day (PL's lag of the maximum after noon, the
        // minimum's lag c aside).
        assert!((parton_logan(tx, tn, rise + PL_C, rise, set) - tn).abs() < 1e-9);
        let t_peak = rise + PL_C + (day + 2.0 * PL_A) / 2.0;
        assert!((parton_logan(tx, tn, t_peak, rise, set) - tx).abs() < 1e-9);
        assert!((t_peak - (12.0 + PL_A + PL_C)).abs() < 1e-9);
        // Sunset: sin(pi (D - c)/(D + 2a)) of the range.
        let at_set = tn + (tx - tn) * (std::f64::consts::PI * (day - PL_C) / (day + 2.0 * PL_A)).sin();
        assert!((parton_logan(tx, tn, set, rise, set) - at_set).abs() < 1e-9);
        // Night: continuous at sunset and at the next minimum, falling in between, and
        // 2.2 e-folds over the night (normalized): at mid-night the closed form.
        assert!((parton_logan(tx, tn, set + 1e-9, rise, set) - at_set).abs() < 1e-6);
        assert!((parton_logan(tx, tn, rise + PL_C - 1e-9, rise, set) - tn).abs() < 1e-6);
        let z = 24.0 - (set - rise - PL_C);
        let e = (-PL_B).exp();
        let mid = (tn - at_set * e + (at_set - tn) * (-PL_B * 0.5).exp()) / (1.0 - e);
        assert!((parton_logan(tx, tn, set + z / 2.0, rise, set) - mid).abs() < 1e-9);
        let mut last = f64::INFINITY;
        for k in 0..=20 {
            let t = parton_logan(tx, tn, set + z * k as f64 / 20.0, rise, set);
            assert!(t <= last + 1e-12, "{k} {t}");
            last = t;
        }
    }

    #[test]
    fn goettsche_olesen_closed_form() {
        let (tx, tn, peak, rise, set) = (328.0, 288.0, 13.0, 4.7, 19.3);
        let w = 2.0 * (peak - rise);
        assert!((ground_temperature(tx, tn, peak, rise, rise, set) - tn).abs() < 1e-9);
        assert!((ground_temperature(tx, tn, peak, peak, rise, set) - tx).abs() < 1e-9);
        let pi = std::f64::consts::PI;
        let x0 = pi * (set - peak) / w;
        let at_set = tn + (tx - tn) * x0.cos();
        assert!((ground_temperature(tx, tn, peak, set, rise, set) - at_set).abs() < 1e-9);
        // The decay continues the cosine's slope at sunset.
        let h = 1e-5;
        let before = (at_set - ground_temperature(tx, tn, peak, set - h, rise, set)) / h;
        let after = (ground_temperature(tx, tn, peak, set + h, rise, set) - at_set) / h;
        assert!((before - after).abs() < 1e-3 * before.abs(), "{before} {after}");
        // One time constant after sunset, 1/e of the sunset excess.
        let k = w / pi / x0.tan();
        let t_k = ground_temperature(tx, tn, peak, set + k, rise, set);
        assert!((t_k - (tn + (at_set - tn) / std::f64::consts::E)).abs() < 1e-9);
        // Just before the next sunrise, within 0.5 K of the minimum.
        assert!(ground_temperature(tx, tn, peak, rise - 1e-6, rise, set) - tn < 0.5);
    }

    #[test]
    fn boundary_layer_profiles_and_hydrostatic_pressure() {
        let g_cp = 9.80665 / 1004.7;
        let day = BoundaryLayer {
            z_ground: 1300.0,
            t_surface: 306.0,
            t_free_ground: 299.7,
            dtdz_free: -0.0065,
            inversion_depth: 200.0,
            adiabatic: g_cp,
        };
        // Holzworth: the dry adiabat from 306 K meets the free line 6.3 K warmer at the
        // ground where 6.3 = (g/cp - 0.0065) dz.
        let top = day.top();
        assert!((top - 1300.0 - 6.3 / (g_cp - 0.0065)).abs() < 1e-9);
        let tf = |z: f64| 299.7 - 0.0065 * (z - 1300.0);
        let (t, d) = day.temperature(2000.0, tf(2000.0), -0.0065);
        assert!((t - (306.0 - g_cp * 700.0)).abs() < 1e-12 && d == -g_cp);
        assert_eq!(day.temperature(top + 10.0, tf(top + 10.0), -0.0065), (tf(top + 10.0), -0.0065));
        // The warm layer lowers the pressure below its top: ln(p/p_free) against a
        // midpoint-rule integral of (g/R)(1/T - 1/T_free).
        let (g, r) = (9.79, 287.05);
        let z = 1500.0;
        let lr = day.log_pressure_ratio(z, day.temperature(z, tf(z), -0.0065).0, tf(z), tf(top), g, r);
        let n = 20_000;
        let dz = (top - z) / n as f64;
        let mut sum = 0.0;
        for k in 0..n {
            let zz = z + (k as f64 + 0.5) * dz;
            sum += (1.0 / day.temperature(zz, tf(zz), -0.0065).0 - 1.0 / tf(zz)) * dz;
        }
        assert!((lr - g / r * sum).abs() < 1e-9, "{lr} {}", g / r * sum);
        assert!(lr < 0.0);
        assert_eq!(day.log_pressure_ratio(top + 1.0, tf(top + 1.0), tf(top + 1.0), tf(top), g, r), 0.0);
        // Night: a 15 K inversion, 200 m deep, tapering linearly; warming upward.
        let night = BoundaryLayer { t_surface: 284.7, ..day };
        assert_eq!(night.top(), 1500.0);
        let (t, d) = night.temperature(1400.0, tf(1400.0), -0.0065);
        assert!((t - (tf(1400.0) - 7.5)).abs() < 1e-9 && (d - (-0.0065 + 15.0 / 200.0)).abs() < 1e-12);
        assert_eq!(night.temperature(1600.0, tf(1600.0), -0.0065).0, tf(1600.0));
        assert!(night.log_pressure_ratio(1300.0, 284.7, 299.7, tf(1500.0), g, r) > 0.0);
        // inverse_integral: the isothermal limit.
        assert!((inverse_integral(0.0, 100.0, 300.0, 300.0) - 100.0 / 300.0).abs() < 1e-15);
    }

    #[test]
    fn upwelling_through_a_grey_slab() {
        let b = SIGMA * 290f64.powi(4);
        // No layer (the aerobot at the ground: the two downwelling fluxes are one): the
        // ground's flux unchanged.
        assert_eq!(longwave_up_through_layer(600.0, 340.0, 340.0, 290.0), 600.0);
        // Closed form: the sky at 273 W/m2 above, 340 at the ground, slab at 290 K:
        // eps = 67/(b - 273), passing (1 - eps) of 600 and emitting eps b.
        let eps = 67.0 / (b - 273.0);
        let up = longwave_up_through_layer(600.0, 340.0, 273.0, 290.0);
        assert!((up - ((1.0 - eps) * 600.0 + eps * b)).abs() < 1e-9, "{up}");
        assert!(up < 600.0 && up > b);
        // A black slab (the ground sees only its emission) passes nothing of the ground.
        assert!((longwave_up_through_layer(600.0, b, 0.0, 290.0) - b).abs() < 1e-9);
        // Inconsistent inputs stay within the two limits (eps clamped to 0..1).
        assert_eq!(longwave_up_through_layer(600.0, 200.0, 273.0, 290.0), 600.0);
        assert!((longwave_up_through_layer(600.0, 900.0, 273.0, 290.0) - b).abs() < 1e-9);
        assert_eq!(longwave_up_through_layer(600.0, 340.0, 500.0, 290.0), 600.0);
    }

    #[test]
    fn ground_and_wind() {
        assert!((longwave_up(1.0, 300.0, 0.0) - SIGMA * 300f64.powi(4)).abs() < 1e-9);
        assert_eq!(wind_profile_factor(5000.0, 1300.0, 10.0, 0.0), 1.0);
        assert_eq!(wind_profile_factor(1300.0, 1300.0, 10.0, 0.14), 0.0);
        assert!((wind_profile_factor(1310.0, 1300.0, 10.0, 0.14) - 1.0).abs() < 1e-12);
    }
}
