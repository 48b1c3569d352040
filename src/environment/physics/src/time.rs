//! UTC date and time: a small ISO 8601 parser for `start_utc` and the Julian day.
//!
//! Accepted forms (the extended calendar format of ISO 8601, docs/environment.md):
//! `YYYY-MM-DDThh:mm[:ss[.fff]]` followed by `Z` or an offset `+hh:mm` / `-hh:mm`
//! (or `+hhmm`, `+hh`). A space may stand for the `T`. A time without a zone designator
//! is refused: the environment must not guess the zone. Leap seconds (`ss = 60`) are
//! accepted and counted as the next second.

use std::fmt;

/// Why a `start_utc` string was refused.
#[derive(Clone, Debug, PartialEq)]
pub struct ParseError {
    /// What is wrong, in words.
    pub reason: &'static str,
}

impl fmt::Display for ParseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.reason)
    }
}

/// A UTC instant as a Julian day number (days since -4712-01-01 12:00 UT).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JulianDay(pub f64);

impl JulianDay {
    /// This instant plus `seconds`.
    pub fn plus_seconds(self, seconds: f64) -> Self {
        JulianDay(self.0 + seconds / 86_400.0)
    }

    /// Minutes after 00:00 UTC of this instant's UTC day.
    pub fn utc_minutes_of_day(self) -> f64 {
        let f = (self.0 + 0.5).rem_euclid(1.0);
        f * 1440.0
    }
}

/// Days from the civil date to 1970-01-01 (proleptic Gregorian; Hinnant's algorithm,
/// "chrono-Compatible Low-Level Date Algorithms", days_from_civil).
fn days_from_civil(y: i64, m: i64, d: i64) -> i64 {
    let y = if m <= 2 { y - 1 } else { y };
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let mp = (m + 9) % 12;
    let doy = (153 * mp + 2) / 5 + d - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    era * 146_097 + doe - 719_468
}

fn is_leap(y: i64) -> bool {
    (y % 4 == 0 && y % 100 != 0) || y % 400 == 0
}

fn days_in_month(y: i64, m: i64) -> i64 {
    match m {
        1 | 3 | 5 | 7 | 8 | 10 | 12 => 31,
        4 | 6 | 9 | 11 => 30,
        _ if is_leap(y) => 29,
        _ => 28,
    }
}

/// Julian day of 1970-01-01T00:00:00Z.
const JD_UNIX_EPOCH: f64 = 2_440_587.5;

fn err(reason: &'static str) -> ParseError {
    ParseError { reason }
}

/// Reads exactly `n` ASCII digits at `*pos`.
fn digits(b: &[u8], pos: &mut usize, n: usize, what: &'static str) -> Result<i64, ParseError> {
    if *pos + n > b.len() || !b[*pos..*pos + n].iter().all(u8::is_ascii_digit) {
        return Err(err(what));
    }
    let v = b[*pos..*pos + n].iter().fold(0i64, |a, &c| a * 10 + i64::from(c - b'0'));
    *pos += n;
    Ok(v)
}

fn expect(b: &[u8], pos: &mut usize, c: u8, what: &'static str) -> Result<(), ParseError> {
    if b.get(*pos) == Some(&c) {
        *pos += 1;
        Ok(())
    } else {
        Err(err(what))
    }
}

/// Parses an ISO 8601 UTC date-time (see the module notes) into a Julian day.
pub fn parse_iso8601(s: &str) -> Result<JulianDay, ParseError> {
    let b = s.trim().as_bytes();
    let mut i = 0;
    let y = digits(b, &mut i, 4, "expected a four-digit year, e.g. 2022-07-16T12:45:00Z")?;
    expect(b, &mut i, b'-', "expected '-' after the year")?;
    let mo = digits(b, &mut i, 2, "expected a two-digit month")?;
    expect(b, &mut i, b'-', "expected '-' after the month")?;
    let d = digits(b, &mut i, 2, "expected a two-digit day")?;
    if !(1..=12).contains(&mo) {
        return Err(err("month out of range 01-12"));
    }
    if d < 1 || d > days_in_month(y, mo) {
        return Err(err("day out of range for the month"));
    }
    match b.get(i) {
        Some(b'T') | Some(b't') | Some(b' ') => i += 1,
        _ => return Err(err("expected 'T' and a time after the date (hh:mm:ss and a zone)")),
    }
    let h = digits(b, &mut i, 2, "expected a two-digit hour")?;
    expect(b, &mut i, b':', "expected ':' after the hour")?;
    let mi = digits(b, &mut i, 2, "expected two-digit minutes")?;
    let mut sec = 0.0;
    if b.get(i) == Some(&b':') {
        i += 1;
        sec = digits(b, &mut i, 2, "expected two-digit seconds")? as f64;
        if matches!(b.get(i), Some(b'.') | Some(b',')) {
            i += 1;
            let start = i;
            let mut scale = 0.1;
            while i < b.len() && b[i].is_ascii_digit() {
                sec += f64::from(b[i] - b'0') * scale;
                scale *= 0.1;
                i += 1;
            }
            if i == start {
                return Err(err("expected digits after the decimal mark of the seconds"));
            }
        }
    }
    if h > 24 || (h == 24 && (mi > 0 || sec > 0.0)) {
        return Err(err("hour out of range 00-24"));
    }
    if mi > 59 {
        return Err(err("minutes out of range 00-59"));
    }
    if sec >= 61.0 {
        return Err(err("seconds out of range 00-60"));
    }
    let offset_min = match b.get(i) {
        Some(b'Z') | Some(b'z') => {
            i += 1;
            0
        }
        Some(&c @ (b'+' | b'-')) => {
            i += 1;
            let oh = digits(b, &mut i, 2, "expected a two-digit hour in the zone offset")?;
            let om = if b.get(i) == Some(&b':') {
                i += 1;
                digits(b, &mut i, 2, "expected two-digit minutes in the zone offset")?
            } else if i < b.len() {
                digits(b, &mut i, 2, "expected two-digit minutes in the zone offset")?
            } else {
                0
            };
            if oh > 23 || om > 59 {
                return Err(err("zone offset out of range"));
            }
            let sign = if c == b'+' { 1 } else { -1 };
            sign * (oh * 60 + om)
        }
        None => return Err(err("no time zone: end the time with 'Z' (UTC) or an offset such as '-07:00'")),
        Some(_) => return Err(err("unexpected character after the time")),
    };
    if i != b.len() {
        return Err(err("unexpected characters after the time zone"));
    }
    let days = days_from_civil(y, mo, d) as f64;
    let seconds = ((h * 60 + mi - offset_min) * 60) as f64 + sec;
    Ok(JulianDay(JD_UNIX_EPOCH + days + seconds / 86_400.0))
}

/// The civil date of a day count from 1970-01-01 (Hinnant's civil_from_days, the inverse
/// of [`days_from_civil`]).
fn civil_from_days(z: i64) -> (i64, i64, i64) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    (yoe + era * 400 + i64::from(m <= 2), m, d)
}

/// `jd` as ISO 8601 UTC to the nearest second, `YYYY-MM-DDThh:mm:ssZ` (what
/// [`parse_iso8601`] reads back).
pub fn format_iso8601(jd: JulianDay) -> String {
    let seconds = ((jd.0 - JD_UNIX_EPOCH) * 86_400.0).round() as i64;
    let (days, s) = (seconds.div_euclid(86_400), seconds.rem_euclid(86_400));
    let (y, m, d) = civil_from_days(days);
    format!("{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z", s / 3600, s / 60 % 60, s % 60)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_julian_days() {
        // J2000.0 is JD 2451545.0 at 2000-01-01T12:00:00 (Meeus, Astronomical Algorithms,
        // ch. 7); Meeus example 7.a: 1957-10-04.81 = JD 2436116.31.
        assert_eq!(parse_iso8601("2000-01-01T12:00:00Z").unwrap().0, 2_451_545.0);
        let jd = parse_iso8601("1957-10-04T19:26:24Z").unwrap().0;
        assert!((jd - 2_436_116.31).abs() < 1e-6, "{jd}");
        // Offsets, fractions, a space for T, a leap day.
        let a = parse_iso8601("2022-07-16T12:45:00Z").unwrap().0;
        let b = parse_iso8601("2022-07-16T05:45:00-07:00").unwrap().0;
        let c = parse_iso8601("2022-07-16 14:45:00.000+0200").unwrap().0;
        assert!((a - b).abs() < 1e-9 && (a - c).abs() < 1e-9);
        assert!(parse_iso8601("2024-02-29T00:00Z").is_ok());
        let half = parse_iso8601("2022-07-16T12:45:00.5Z").unwrap().0;
        assert!(((half - a) * 86_400.0 - 0.5).abs() < 1e-4);
    }

    #[test]
    fn refuses_malformed_or_zoneless_times() {
        for bad in [
            "",
            "2022-07-16",
            "2022-07-16T12:45:00",
            "2022-13-01T00:00Z",
            "2023-02-29T00:00Z",
            "2022-07-16T25:00Z",
            "2022-07-16T12:61Z",
            "2022-07-16T12:45:00Zjunk",
            "22-07-16T12:45Z",
            "2022-07-16T12:45:00.Z",
        ] {
            assert!(parse_iso8601(bad).is_err(), "accepted {bad:?}");
        }
    }

    #[test]
    fn minutes_of_day() {
        let jd = parse_iso8601("2022-07-16T20:02:30Z").unwrap();
        assert!((jd.utc_minutes_of_day() - (20.0 * 60.0 + 2.5)).abs() < 1e-6);
        let later = jd.plus_seconds(4.0 * 3600.0);
        assert!((later.utc_minutes_of_day() - 2.5).abs() < 1e-6);
    }

    #[test]
    fn formatting_reads_back() {
        for s in
            ["2022-07-16T19:45:00Z", "2000-02-29T00:00:00Z", "1999-12-31T23:59:59Z", "2100-03-01T12:00:01Z"]
        {
            assert_eq!(format_iso8601(parse_iso8601(s).unwrap()), s);
        }
        let later = parse_iso8601("2022-07-16T12:45:00Z").unwrap().plus_seconds(7.0 * 3600.0);
        assert_eq!(format_iso8601(later), "2022-07-16T19:45:00Z");
        let next_day = parse_iso8601("2022-12-31T20:00:00+02:00").unwrap().plus_seconds(6.0 * 3600.0);
        assert_eq!(format_iso8601(next_day), "2023-01-01T00:00:00Z");
    }
}
