//! Venus: local solar time with the retrograde rotation, the sun's zenith angle, diffuse
//! solar and thermal fluxes in the clouds, super-rotating winds.
//!
//! Every number with its source (or marked as an approximation) is in
//! docs/environment.md, section "Venus".

use planet::SIGMA;

/// Venus's mean solar day [s] (116.75 Earth days). Venus turns retrograde, so the sun
/// rises in the west and the local solar time at a fixed longitude advances 24 h per
/// 116.75 Earth days.
pub const SOLAR_DAY: f64 = 116.75 * 86_400.0;

/// Total solar irradiance at Venus's mean distance [W/m2]: 1361 W/m2 at 1 AU (Kopp and
/// Lean 2011) over 0.723 33 AU squared.
pub const SOLAR_CONSTANT: f64 = 1361.0 / (0.723_33 * 0.723_33);

/// Downward and upward diffuse solar flux at the reference level, as fractions of the
/// horizontal incident flux `mu0 S`, at the reference zenith angle [`ZENITH_REF_DEG`]
/// (approximation: no published flux profile could be digitised here, docs/environment.md
/// "Solar fluxes"; their net, 0.09, lies between the published bounds
/// [`NET_FRACTION_BOUNDS`]). At other zenith angles they scale by [`escape_factor`].
pub const DOWN_FRACTION_REF: f64 = 0.45;
pub const UP_FRACTION_REF: f64 = 0.36;
/// Published bounds on the net downward solar flux in the middle cloud, as a fraction of
/// `mu0 S` (docs/environment.md "Solar fluxes"): above, the 2.6 % of the incident sunlight
/// that reaches the surface in the global mean (Titov et al. 2007), which the cloud and
/// sub-cloud air only add to; below, the 24 % the planet absorbs (Bond albedo 0.76, Haus
/// et al. 2016) less the about half of it absorbed at and above the upper cloud, 57.5-71
/// km (Crisp 1986; Titov et al. 2007).
pub const NET_FRACTION_BOUNDS: (f64, f64) = (0.026, 0.5 * (1.0 - 0.76));
/// The reference level of those fractions [m].
pub const Z_FLUX_REF: f64 = 55_000.0;
/// The zenith angle at which the reference fractions hold [deg]: the Pioneer Venus large
/// probe's during its descent (Tomasko et al. 1980), the profile the fractions stand for.
pub const ZENITH_REF_DEG: f64 = 65.7;

/// Escape function of a thick conservatively scattering cloud in the Eddington
/// approximation, `K(mu0) = (1 + 3/2 mu0)/2`, normalised so that `2 int_0^1 K mu dmu = 1`
/// (the Milne problem's emergent intensity, Eddington's `2/3 + mu`; by reciprocity the
/// depth field for a beam at `mu0` is `K(mu0) mu0 S` times a depth profile, Sobolev 1975
/// ch. 3; Shettle and Weinman 1970's thick-layer transmission `2/3 + mu0`).
pub fn escape_function(mu0: f64) -> f64 {
    0.5 * (1.0 + 1.5 * mu0)
}

/// How the diffuse fluxes per unit `mu0 S` at `mu0` compare with those at the reference
/// zenith angle: `K(mu0)/K(cos 65.7 deg)` (1 at the probe's zenith angle).
pub fn escape_factor(mu0: f64) -> f64 {
    escape_function(mu0) / escape_function(ZENITH_REF_DEG.to_radians().cos())
}

/// The insolation-weighted mean of [`escape_factor`] over the sunlit disk, `2 int_0^1
/// escape_factor(mu) mu dmu = 1/K(cos 65.7 deg)` (about 1.237): what turns a
/// reference fraction into the planet-mean fraction the published bounds are.
pub fn planet_mean_escape_factor() -> f64 {
    1.0 / escape_function(ZENITH_REF_DEG.to_radians().cos())
}
/// Scaled extinction `(1 - g) k` of the middle cloud [1/m] (approximation: extinction
/// about 1.2 per km and asymmetry parameter 0.75, the order of the Pioneer Venus cloud
/// models, Tomasko et al. 1980; Ragent and Blamont 1980).
pub const SCALED_EXTINCTION: f64 = 0.25 * 1.2e-3;
/// The altitudes over which the flux profile is applied [m]; outside, the edge values
/// hold (the cloud deck from the lower-cloud base to the upper-cloud top, Tomasko et al.
/// 1980: layer bases at 47.9, 49.7 and 57.5 km).
pub const Z_FLUX_MIN: f64 = 47_500.0;
pub const Z_FLUX_MAX: f64 = 70_000.0;

/// Local solar time [h] at longitude `lon_deg` (east positive) and time `t` [s], given
/// the local solar time `lst0` [h] at `lon0_deg` at time 0. The subsolar point moves
/// east (retrograde rotation), so places to the west are later in the day.
pub fn local_solar_time(t: f64, lon_deg: f64, lst0: f64, lon0_deg: f64) -> f64 {
    (lst0 + 24.0 * t / SOLAR_DAY - (lon_deg - lon0_deg) / 15.0).rem_euclid(24.0)
}

/// Solar zenith angle [rad] at latitude `lat_deg` and local solar time `lst` [h], with
/// the sun on the equator (approximation: the subsolar latitude stays within 2.6 deg,
/// Venus's obliquity being 177.4 deg).
pub fn zenith(lat_deg: f64, lst: f64) -> f64 {
    let h = ((lst - 12.0) * 15.0).to_radians();
    (lat_deg.to_radians().cos() * h.cos()).clamp(-1.0, 1.0).acos()
}

/// Diffuse solar fluxes `(down, up)` [W/m2] at altitude `z` [m] for the zenith angle
/// `zen` [rad]; zero with the sun on or below the horizon (`cos(zen)` within rounding
/// of zero counts as on it, so that sunset at 18 h is dark).
///
/// Two-stream diffusion in a conservatively scattering cloud (Eddington): the net flux
/// `F = F_down - F_up` is constant with height and the sum grows upward as
/// `d(F_down + F_up)/dz = 3/2 (1 - g) k F`. Anchored at 55 km to the reference fractions
/// times [`escape_factor`]`(mu0)`: the whole diffuse field deep in the cloud (down, up and
/// net alike) follows the escape function.
pub fn solar_fluxes(z: f64, zen: f64) -> (f64, f64) {
    let mu0 = zen.cos();
    if mu0 <= f64::EPSILON {
        return (0.0, 0.0);
    }
    let z = z.clamp(Z_FLUX_MIN, Z_FLUX_MAX);
    let f_in = mu0 * SOLAR_CONSTANT * escape_factor(mu0);
    let net = (DOWN_FRACTION_REF - UP_FRACTION_REF) * f_in;
    let sum_ref = (DOWN_FRACTION_REF + UP_FRACTION_REF) * f_in;
    let sum = (sum_ref + 1.5 * SCALED_EXTINCTION * net * (z - Z_FLUX_REF)).max(net);
    (0.5 * (sum + net), 0.5 * (sum - net))
}

/// Net upward thermal flux [W/m2] at latitude `lat_deg`: in radiative balance on the
/// diurnal mean it equals the diurnal-mean net downward solar flux of [`solar_fluxes`]
/// (approximation). With `mu0 = c cos h`, `c = cos(lat)`, over the hour angle h of the
/// day (sun on the equator), `(1/2 pi) int (DOWN - UP) S mu0 K(mu0)/K_ref dh = (DOWN - UP)
/// S (c/pi) (1 + (3 pi/8) c)/(1 + 1.5 cos 65.7 deg)`: about 100 W/m2 at 5 deg.
pub fn thermal_net_up(lat_deg: f64) -> f64 {
    let c = lat_deg.to_radians().cos().max(0.0);
    let mu_ref = ZENITH_REF_DEG.to_radians().cos();
    (DOWN_FRACTION_REF - UP_FRACTION_REF) * SOLAR_CONSTANT * c / std::f64::consts::PI
        * (1.0 + 3.0 * std::f64::consts::PI / 8.0 * c)
        / (1.0 + 1.5 * mu_ref)
}

/// Thermal fluxes `(up, down)` [W/m2] at air temperature `t` [K]: in the optically thick
/// clouds (diffusion limit) their mean is the local blackbody flux and their difference
/// the net upward flux `net_up`.
pub fn thermal_fluxes(t: f64, net_up: f64) -> (f64, f64) {
    let b = SIGMA * t.powi(4);
    (b + 0.5 * net_up, b - 0.5 * net_up)
}

/// Equatorial westward (retrograde) zonal wind speed [m/s] against altitude [m]:
/// linear between the points of [`ZONAL_PROFILE`].
pub fn zonal_speed_equator(z: f64) -> f64 {
    interpolate(&ZONAL_PROFILE, z)
}

/// `(altitude [m], westward speed [m/s])`: 1 m/s near the surface (Counselman et al.
/// 1979, Pioneer Venus probe tracking); 60 m/s at the cloud base, 47 km (Venus Express
/// VIRTIS 1.74 um cloud tracking, "60-70 m/s", Sanchez-Lavega et al. 2008); 67.7 m/s at
/// 53.6 km, the mean of the VEGA balloons' 69.4 m/s (VEGA-1, 7 deg N) and 66.0 m/s (VEGA-2,
/// 7 deg S) at 53-54 km (Crisp et al. 1990; Sagdeev et al. 1986; Preston et al. 1986:
/// about 70 m/s); 100 m/s at 65 km (Counselman et al. 1980, "about 100 m/s at about 65 km"
/// at all four Pioneer Venus probes); 105 m/s at the cloud tops, 66 km (VIRTIS 0.38 um,
/// Sanchez-Lavega et al. 2008); held above.
pub const ZONAL_PROFILE: [(f64, f64); 6] = [
    (0.0, 1.0),
    (47_000.0, 60.0),
    (53_600.0, 67.7),
    (65_000.0, 100.0),
    (66_000.0, 105.0),
    (100_000.0, 105.0),
];

/// Latitude where the zonal wind starts to fall linearly to zero at the pole [deg]
/// (Sanchez-Lavega et al. 2008: nearly constant with latitude equatorward of about 50 deg,
/// decreasing linearly poleward; the 50 deg break is read from their description).
pub const ZONAL_BREAK_LAT: f64 = 50.0;

/// Peak poleward meridional wind [m/s] against altitude [m] (approximation joining the
/// published bounds): none at and below 55 km, where the Pioneer Venus probes found the
/// flow between 25 and 55 km slanted equatorward (Counselman et al. 1979; not modelled),
/// rising to 10 m/s at the cloud tops, 66 km (the VIRTIS peak at 55 deg S, Sanchez-Lavega
/// et al. 2008, who bound the flow below the cloud tops at 5 m/s: 4.5 m/s here at 60 km).
pub const MERIDIONAL_PROFILE: [(f64, f64); 3] = [(0.0, 0.0), (55_000.0, 0.0), (66_000.0, 10.0)];

/// `(east, north)` wind [m/s] at altitude `z` [m] and latitude `lat_deg`: westward zonal
/// flow from [`ZONAL_PROFILE`] with the latitude taper, and a poleward Hadley-cell flow
/// `v_max(z) sin(2 lat)` (approximation for the latitude shape).
pub fn wind(z: f64, lat_deg: f64) -> (f64, f64) {
    let a = lat_deg.abs().min(90.0);
    let taper = if a <= ZONAL_BREAK_LAT { 1.0 } else { (90.0 - a) / (90.0 - ZONAL_BREAK_LAT) };
    let east = -zonal_speed_equator(z) * taper;
    let north = interpolate(&MERIDIONAL_PROFILE, z) * (2.0 * lat_deg.to_radians()).sin();
    (east, north)
}

/// Piecewise-linear interpolation in a table sorted by its first column; the end values
/// hold outside.
fn interpolate(table: &[(f64, f64)], x: f64) -> f64 {
    let (first, last) = (table[0], table[table.len() - 1]);
    if x <= first.0 {
        return first.1;
    }
    if x >= last.0 {
        return last.1;
    }
    let k = table.partition_point(|p| p.0 <= x);
    let (a, b) = (table[k - 1], table[k]);
    a.1 + (b.1 - a.1) * (x - a.0) / (b.0 - a.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zenith_at_local_noon_is_the_latitude() {
        for lat in [-40.0, 0.0, 5.0, 30.0, 70.0] {
            let z = zenith(lat, 12.0).to_degrees();
            assert!((z - f64::abs(lat)).abs() < 1e-9, "lat {lat}: {z}");
        }
        assert!((zenith(5.0, 6.0).to_degrees() - 90.0).abs() < 1e-9);
        assert!((zenith(5.0, 18.0).to_degrees() - 90.0).abs() < 1e-9);
        assert!(zenith(5.0, 0.0).to_degrees() > 170.0);
    }

    #[test]
    fn no_sun_between_sunset_and_sunrise() {
        for k in 0..=1200 {
            let lst = 18.0 + 12.0 * k as f64 / 1200.0; // 18 h .. 30 h = 6 h
            let lst = lst.rem_euclid(24.0);
            let zen = zenith(5.0, lst);
            let (d, u) = solar_fluxes(55_000.0, zen);
            assert_eq!((d, u), (0.0, 0.0), "sun at {lst} h");
        }
        let (d, u) = solar_fluxes(55_000.0, zenith(5.0, 12.0));
        assert!(d > u && u > 0.0);
    }

    #[test]
    fn local_solar_time_turns_retrograde() {
        let day = 86_400.0;
        let a = local_solar_time(0.0, 0.0, 18.0, 0.0);
        let b = local_solar_time(day, 0.0, 18.0, 0.0);
        assert!((b - a - 24.0 / 116.75).abs() < 1e-12);
        // The sun rises in the west: 15 deg west of the reference it is an hour later.
        assert!((local_solar_time(0.0, -15.0, 18.0, 0.0) - 19.0).abs() < 1e-12);
        assert!((local_solar_time(0.0, 15.0, 6.5, 0.0) - 5.5).abs() < 1e-12);
    }

    #[test]
    fn zonal_wind_at_55_km_is_westward_and_tens_of_m_per_s() {
        let (u, v) = wind(55_000.0, 5.0);
        assert!(u < -10.0 && u > -100.0, "{u}");
        assert_eq!(v, 0.0);
        let (_, v) = wind(60_000.0, 45.0);
        assert!((v - 50.0 / 11.0).abs() < 1e-9, "{v}");
        let (_, v_south) = wind(60_000.0, -5.0);
        assert!(v_south < 0.0, "poleward in the south too");
        assert_eq!(wind(55_000.0, 90.0).0, 0.0);
    }

    #[test]
    fn zonal_wind_at_the_vega_float_is_the_balloons_measured_mean() {
        // VEGA-1 69.4 m/s at 7 deg N, VEGA-2 66.0 m/s at 7 deg S, both at 53-54 km
        // (Crisp et al. 1990): the profile gives their mean at either latitude.
        for lat in [7.0, -7.0] {
            let (u, _) = wind(53_600.0, lat);
            assert!((u + 0.5 * (69.4 + 66.0)).abs() < 1e-9, "{u} at {lat} deg");
            assert!((-69.4..=-66.0).contains(&wind(53_000.0, lat).0));
        }
        // Faster upward through the clouds to the cloud tops (probe tracking, cloud tracking).
        let mut last = 0.0;
        for z in [0.0, 20_000.0, 47_000.0, 53_600.0, 58_000.0, 62_000.0, 65_000.0, 66_000.0] {
            let u = zonal_speed_equator(z);
            assert!(u > last, "{u} m/s at {z} m");
            last = u;
        }
        assert_eq!(zonal_speed_equator(70_000.0), 105.0);
        // One circuit of a drifter at 53.6 km and 7 deg: 2 pi (R + z) cos(lat)/u, 6.5 days.
        let u = -wind(53_600.0, 7.0).0;
        let days =
            2.0 * std::f64::consts::PI * (6_051_800.0 + 53_600.0) * 7f64.to_radians().cos() / u / 86_400.0;
        assert!((days - 6.51).abs() < 0.01, "{days} days");
    }

    #[test]
    fn escape_function_closed_form() {
        // Normalised: 2 int_0^1 K mu dmu = 2 (1/4 + 1/4) = 1; K(0) = 1/2, K(1) = 5/4.
        assert_eq!(escape_function(0.0), 0.5);
        assert_eq!(escape_function(1.0), 1.25);
        let n = 100_000;
        let norm: f64 = (0..n)
            .map(|k| (k as f64 + 0.5) / n as f64)
            .map(|m| 2.0 * escape_function(m) * m / n as f64)
            .sum();
        assert!((norm - 1.0).abs() < 1e-9, "{norm}");
        // 1 at the probe's zenith angle; overhead (1 + 1.5)/(1 + 1.5 cos 65.7 deg) = 1.546.
        assert!((escape_factor(ZENITH_REF_DEG.to_radians().cos()) - 1.0).abs() < 1e-15);
        let mu_ref = ZENITH_REF_DEG.to_radians().cos();
        assert!((escape_factor(1.0) - 2.5 / (1.0 + 1.5 * mu_ref)).abs() < 1e-15);
        assert!((escape_factor(1.0) - 1.546).abs() < 1e-3, "{}", escape_factor(1.0));
        // The disk mean: 2 int_0^1 factor mu dmu, against its closed form.
        let mean: f64 =
            (0..n).map(|k| (k as f64 + 0.5) / n as f64).map(|m| 2.0 * escape_factor(m) * m / n as f64).sum();
        assert!((mean - planet_mean_escape_factor()).abs() < 1e-9, "{mean}");
        assert!((planet_mean_escape_factor() - 1.2367).abs() < 1e-4);
    }

    /// Chandrasekhar's H-function of conservative isotropic scattering at `mu`, from
    /// `1/H(mu) = (1/2) int_0^1 mu' H(mu')/(mu + mu') dmu'` (midpoint rule; the geometric
    /// mean of successive iterates damps the iteration's scale flip).
    fn chandrasekhar_h(mu: f64) -> f64 {
        let n = 400;
        let nodes: Vec<f64> = (0..n).map(|k| (k as f64 + 0.5) / n as f64).collect();
        let inv = |m: f64, h: &[f64]| {
            0.5 * nodes.iter().zip(h).map(|(&x, &hx)| x * hx / (m + x)).sum::<f64>() / n as f64
        };
        let mut h = vec![1.0; n];
        for _ in 0..100 {
            h = nodes.iter().zip(&h).map(|(&m, &hm)| (hm / inv(m, &h)).sqrt()).collect();
        }
        1.0 / inv(mu, &h)
    }

    #[test]
    fn eddington_escape_ratio_is_near_the_exact_one() {
        // Exact (isotropic, conservative): the escape function is (sqrt 3/4) H(mu), H(1) =
        // 2.9078 (Chandrasekhar 1950). The overhead-to-65.7-deg ratio, exact 1.571, is
        // within 2 % of Eddington's 1.546; Sobolev's (3/7)(1 + 2 mu) gives 1.646.
        let mu_ref = ZENITH_REF_DEG.to_radians().cos();
        let h1 = chandrasekhar_h(1.0);
        assert!((h1 - 2.9078).abs() < 1e-3, "H(1) = {h1}");
        let exact = h1 / chandrasekhar_h(mu_ref);
        assert!((exact - 1.571).abs() < 2e-3, "{exact}");
        assert!((escape_factor(1.0) / exact - 1.0).abs() < 0.02);
    }

    #[test]
    fn overhead_sun_gives_more_diffuse_flux_per_unit_mu0_than_the_probe_saw() {
        let at = |zen_deg: f64| {
            let zen = zen_deg.to_radians();
            solar_fluxes(55_000.0, zen).0 / zen.cos()
        };
        let ratio = at(0.0) / at(ZENITH_REF_DEG);
        assert!((1.25..=1.8).contains(&ratio), "{ratio}");
        // At the probe's 65.7 deg the fluxes are the reference fractions of mu0 S.
        let zen = ZENITH_REF_DEG.to_radians();
        let f_in = zen.cos() * SOLAR_CONSTANT;
        let (d, u) = solar_fluxes(Z_FLUX_REF, zen);
        assert!((d / f_in - DOWN_FRACTION_REF).abs() < 1e-12 && (u / f_in - UP_FRACTION_REF).abs() < 1e-12);
        // Fewer per unit mu0 towards the horizon: monotonic in mu0.
        assert!(at(80.0) < at(ZENITH_REF_DEG) && at(ZENITH_REF_DEG) < at(30.0) && at(30.0) < at(0.0));
    }

    #[test]
    fn the_net_solar_flux_lies_within_the_published_bounds() {
        let (lo, hi) = NET_FRACTION_BOUNDS;
        // The bounds are planet means: the insolation-weighted mean over the sunlit disk of
        // the net fraction, at every height of the float band.
        for z in [52_000.0, 55_000.0, 57_500.0, 62_000.0] {
            let n = 2000;
            let (mut net, mut up, mut w) = (0.0, 0.0, 0.0);
            for k in 0..n {
                let mu = (k as f64 + 0.5) / n as f64;
                let (d, u) = solar_fluxes(z, mu.acos());
                net += (d - u) / SOLAR_CONSTANT / n as f64;
                up += u / SOLAR_CONSTANT / n as f64;
                w += mu / n as f64;
            }
            let (net, up) = (net / w, up / w);
            assert!(lo < net && net < hi, "disk-mean net fraction {net} at {z} m");
            assert!((net - (DOWN_FRACTION_REF - UP_FRACTION_REF) * planet_mean_escape_factor()).abs() < 1e-5);
            // The upward flux below the cloud tops stays under the fraction that leaves
            // the planet, the 0.76 Bond albedo (Haus et al. 2016; Crisp 1986: about 75 %).
            assert!(up > 0.0 && up < 0.76, "disk-mean up fraction {up} at {z} m");
        }
        // At each zenith angle: at the probe's 65.7 deg the net is within the bounds; at
        // any, the net is above the surface's share, and in a conservative cloud below its
        // top the downward flux does not exceed the incident one.
        for zen_deg in [0.0_f64, 30.0, 45.0, ZENITH_REF_DEG, 80.0] {
            let f_in = zen_deg.to_radians().cos() * SOLAR_CONSTANT;
            for z in [52_000.0, 55_000.0, 57_500.0, 62_000.0] {
                let (d, u) = solar_fluxes(z, zen_deg.to_radians());
                let net = (d - u) / f_in;
                assert!(lo < net, "net fraction {net} at {z} m, {zen_deg} deg");
                if zen_deg == ZENITH_REF_DEG {
                    assert!(net < hi, "net fraction {net} at {z} m, {zen_deg} deg");
                }
                assert!(u > 0.0 && d < f_in, "down fraction {} at {z} m, {zen_deg} deg", d / f_in);
            }
        }
        // The surface-absorbed 15 W/m2 at the probe's 67 deg (Tomasko et al. 1979) is
        // 1.5 % of mu0 S there, under the lower bound: the bound is the looser one.
        let surface = 15.0 / (67f64.to_radians().cos() * SOLAR_CONSTANT);
        assert!(surface < lo, "{surface}");
    }

    #[test]
    fn thermal_net_is_the_diurnal_mean_net_solar_flux() {
        // The closed form against the day's mean of the net solar flux over the hour angle.
        for lat in [0.0_f64, 5.0, 30.0, 60.0] {
            let n = 20_000;
            let mean: f64 = (0..n)
                .map(|k| 24.0 * (k as f64 + 0.5) / n as f64)
                .map(|lst| {
                    let (d, u) = solar_fluxes(Z_FLUX_REF, zenith(lat, lst));
                    (d - u) / n as f64
                })
                .sum();
            assert!(
                (thermal_net_up(lat) - mean).abs() < 1e-3 * mean,
                "lat {lat}: {} against {mean}",
                thermal_net_up(lat)
            );
        }
        assert!((thermal_net_up(5.0) - 100.0).abs() < 1.0, "{}", thermal_net_up(5.0));
        assert_eq!(thermal_net_up(90.0), thermal_net_up(90.0).max(0.0));
    }

    #[test]
    fn fluxes_follow_the_two_stream_profile() {
        let zen = 0.0;
        let (d55, u55) = solar_fluxes(Z_FLUX_REF, zen);
        let f_in = SOLAR_CONSTANT * escape_factor(1.0);
        assert!((d55 - DOWN_FRACTION_REF * f_in).abs() < 1e-9);
        assert!((u55 - UP_FRACTION_REF * f_in).abs() < 1e-9);
        let (d62, u62) = solar_fluxes(62_000.0, zen);
        let (d52, u52) = solar_fluxes(52_000.0, zen);
        assert!(d62 > d55 && d55 > d52 && u62 > u55 && u55 > u52);
        assert!(((d62 - u62) - (d52 - u52)).abs() < 1e-9, "net flux conserved");
        // Thermal: mean is sigma T^4, difference the net.
        let (up, down) = thermal_fluxes(300.0, 74.0);
        assert!((up - down - 74.0).abs() < 1e-9);
        assert!((0.5 * (up + down) - SIGMA * 300f64.powi(4)).abs() < 1e-9);
    }
}
