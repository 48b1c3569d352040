//! The sun's position seen from Earth: NOAA's solar-position algorithm.
//!
//! The equations of the NOAA Global Monitoring Laboratory solar calculator spreadsheet
//! (NOAA_Solar_Calculations_day.xls, after Meeus, Astronomical Algorithms, 1991), with
//! Julian centuries of UT standing for TT (Delta T, about 69 s in 2022, shifts the sun's
//! ecliptic longitude by 0.0008 deg). NOAA states the results are theoretically accurate
//! to within a minute of time for sunrise and sunset between +-72 deg latitude, i.e. a few
//! hundredths of a degree in position for 1800-2100. The zenith angle returned is the
//! geometric (unrefracted) one: refraction lifts the apparent sun by 0.02 deg at 20 deg
//! zenith and about 0.5 deg at the horizon (docs/environment.md).

use crate::time::JulianDay;

/// Where the sun is for an observer at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SunPosition {
    /// Geometric solar zenith angle [rad], 0..pi.
    pub zenith: f64,
    /// Apparent declination [rad].
    pub declination: f64,
    /// Equation of time [min] (apparent minus mean solar time).
    pub equation_of_time_min: f64,
    /// Earth-sun distance [AU].
    pub distance_au: f64,
    /// Local apparent (true) solar time [h], 0..24; 12 h is solar noon.
    pub local_solar_time: f64,
}

/// NOAA's solar position at `jd` (UTC) for latitude `lat_deg` (north positive) and
/// longitude `lon_deg` (east positive).
pub fn noaa(jd: JulianDay, lat_deg: f64, lon_deg: f64) -> SunPosition {
    let jc = (jd.0 - 2_451_545.0) / 36_525.0;
    let l0 = (280.466_46 + jc * (36_000.769_83 + jc * 0.000_303_2)).rem_euclid(360.0);
    let m = 357.529_11 + jc * (35_999.050_29 - 0.000_153_7 * jc);
    let e = 0.016_708_634 - jc * (0.000_042_037 + 0.000_000_126_7 * jc);
    let mr = m.to_radians();
    let c = mr.sin() * (1.914_602 - jc * (0.004_817 + 0.000_014 * jc))
        + (2.0 * mr).sin() * (0.019_993 - 0.000_101 * jc)
        + (3.0 * mr).sin() * 0.000_289;
    let true_long = l0 + c;
    let true_anom = (m + c).to_radians();
    let distance_au = 1.000_001_018 * (1.0 - e * e) / (1.0 + e * true_anom.cos());
    let omega = (125.04 - 1_934.136 * jc).to_radians();
    let app_long = (true_long - 0.005_69 - 0.004_78 * omega.sin()).to_radians();
    let eps0 = 23.0 + (26.0 + (21.448 - jc * (46.815 + jc * (0.000_59 - jc * 0.001_813))) / 60.0) / 60.0;
    let eps = (eps0 + 0.002_56 * omega.cos()).to_radians();
    let declination = (eps.sin() * app_long.sin()).asin();
    let y = (eps / 2.0).tan().powi(2);
    let l0r = l0.to_radians();
    let eot = 4.0
        * (y * (2.0 * l0r).sin() - 2.0 * e * mr.sin() + 4.0 * e * y * mr.sin() * (2.0 * l0r).cos()
            - 0.5 * y * y * (4.0 * l0r).sin()
            - 1.25 * e * e * (2.0 * mr).sin())
        .to_degrees();
    // True solar time [min] at the observer's longitude (4 min per degree).
    let tst = (jd.utc_minutes_of_day() + eot + 4.0 * lon_deg).rem_euclid(1440.0);
    let hour_angle = (tst / 4.0 - 180.0).to_radians();
    let lat = lat_deg.to_radians();
    let cos_z = lat.sin() * declination.sin() + lat.cos() * declination.cos() * hour_angle.cos();
    SunPosition {
        zenith: cos_z.clamp(-1.0, 1.0).acos(),
        declination,
        equation_of_time_min: eot,
        distance_au,
        local_solar_time: tst / 60.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::time::parse_iso8601;

    /// The Astronomical Almanac's low-precision solar coordinates (section C, "Low
    /// precision formulas for the Sun", stated accuracy 0.01 deg for 1950-2050): an
    /// independent published algorithm to check NOAA's against.
    fn almanac_low_precision(jd: f64) -> (f64, f64) {
        let n = jd - 2_451_545.0;
        let l = (280.460 + 0.985_647_4 * n).rem_euclid(360.0);
        let g = (357.528 + 0.985_600_3 * n).rem_euclid(360.0).to_radians();
        let lam = (l + 1.915 * g.sin() + 0.020 * (2.0 * g).sin()).to_radians();
        let eps = (23.439 - 0.000_000_4 * n).to_radians();
        let dec = (eps.sin() * lam.sin()).asin();
        let ra = (eps.cos() * lam.sin()).atan2(lam.cos()).to_degrees();
        // Equation of time [min]: mean longitude minus right ascension, 4 min per degree.
        let eot = 4.0 * ((l - ra + 180.0).rem_euclid(360.0) - 180.0);
        (dec.to_degrees(), eot)
    }

    #[test]
    fn black_rock_solar_noon_16_july_2022() {
        let (lat, lon) = (40.87, -119.06);
        // Solar noon: NOAA gives it at 12:00 true solar time; find it by bisection on the
        // local solar time, then compare with the almanac formulas.
        let day = parse_iso8601("2022-07-16T00:00:00Z").unwrap();
        let (mut a, mut b) = (18.0 * 3600.0, 22.0 * 3600.0);
        for _ in 0..60 {
            let mid = 0.5 * (a + b);
            if noaa(day.plus_seconds(mid), lat, lon).local_solar_time < 12.0 {
                a = mid;
            } else {
                b = mid;
            }
        }
        let noon = day.plus_seconds(a);
        let s = noaa(noon, lat, lon);
        let (dec_aa, eot_aa) = almanac_low_precision(noon.0);
        let zen_aa = lat - dec_aa;
        let noon_utc_h = a / 3600.0;
        println!(
            "Black Rock solar noon 2022-07-16: {:.4} h UTC, zenith {:.3} deg (almanac {zen_aa:.3}), \
             declination {:.3} deg (almanac {dec_aa:.3}), EoT {:.2} min (almanac {eot_aa:.2})",
            noon_utc_h,
            s.zenith.to_degrees(),
            s.declination.to_degrees(),
            s.equation_of_time_min
        );
        // Required: within 1 deg of the almanac; NOAA and the almanac formulas
        // agree far closer than that.
        assert!((s.zenith.to_degrees() - zen_aa).abs() < 1.0);
        assert!((s.zenith.to_degrees() - zen_aa).abs() < 0.03);
        assert!((s.equation_of_time_min - eot_aa).abs() < 0.2);
        // Noon = 12 h - lon/15 - EoT: 7.937 h + 12 h + ~6 min: about 20:02 UTC (13:02 PDT).
        assert!((noon_utc_h - (12.0 + 119.06 / 15.0 - eot_aa / 60.0)).abs() < 0.01);
        assert!((noon_utc_h - 20.04).abs() < 0.05);
    }

    #[test]
    fn agrees_with_the_almanac_formulas_through_a_year() {
        let start = parse_iso8601("2022-01-01T00:00:00Z").unwrap();
        let mut worst: f64 = 0.0;
        for k in 0..(365 * 4) {
            let jd = start.plus_seconds(k as f64 * 6.0 * 3600.0);
            let s = noaa(jd, 0.0, 0.0);
            let (dec, eot) = almanac_low_precision(jd.0);
            worst = worst.max((s.declination.to_degrees() - dec).abs());
            assert!((s.equation_of_time_min - eot).abs() < 0.3, "{jd:?}");
        }
        assert!(worst < 0.02, "declination differs by {worst} deg");
    }

    #[test]
    fn sun_below_the_horizon_at_local_midnight() {
        let jd = parse_iso8601("2022-07-16T08:00:00Z").unwrap(); // ~00:06 solar time
        let s = noaa(jd, 40.87, -119.06);
        assert!(s.zenith.to_degrees() > 100.0, "{}", s.zenith.to_degrees());
        assert!(s.local_solar_time < 0.5 || s.local_solar_time > 23.5);
    }
}
