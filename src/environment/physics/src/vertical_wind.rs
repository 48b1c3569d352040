//! The stochastic vertical wind (docs/environment.md, "Stochastic vertical wind"): a
//! smooth random signal of the time alone, the same for every caller that asks at the
//! same time. Counter-based: the random value of each time node is a hash of the seed
//! and the node's index (SplitMix64), so no state is carried from one call to the next;
//! any master at any step size, the built-in environment and the environment FMU, and a
//! restored state all see the same wind to the bit. Integer and IEEE arithmetic only
//! (no libm), so the bits do not depend on the platform's mathematics library.

/// The integral autocorrelation time of the process in units of its node spacing,
/// `int_0^inf rho(lag) d lag / spacing` of the phase-averaged autocorrelation (computed
/// numerically from the Catmull-Rom weights; the test `statistics_match_the_parameters`
/// measures it).
pub const TIME_SCALE_PER_NODE: f64 = 0.6254;

/// SplitMix64's output function (Steele, Lea and Flood 2014).
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// SplitMix64's increment (the golden ratio's fraction in 64 bits).
const GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// Uniforms summed per node (Irwin-Hall: mean 6, variance 1, within +-6 of the mean).
const UNIFORMS: u64 = 12;

/// The unit-variance random value of node `k` for `seed`: 12 uniforms from positions
/// `12 k ..` of the SplitMix64 stream the seed starts, less 6.
fn node(seed: i32, k: i64) -> f64 {
    let start = mix(u64::from(seed as u32).wrapping_add(GAMMA));
    let first = (k as u64).wrapping_mul(UNIFORMS);
    let mut sum = 0.0;
    for j in 0..UNIFORMS {
        let x = mix(start.wrapping_add(first.wrapping_add(j).wrapping_add(1).wrapping_mul(GAMMA)));
        sum += (x >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
    }
    sum - 6.0
}

/// The vertical wind [m/s] at time `t` [s]: rms `rms` [m/s], integral autocorrelation
/// time `time_scale` [s], random stream `seed`. The node values are joined by a
/// Catmull-Rom spline (continuous in value and slope) and divided by the spline's own
/// rms at that phase, so that the variance is `rms^2` at every time, not only at the
/// nodes. Zero, exactly, when `rms` is 0.
pub fn vertical_wind(rms: f64, time_scale: f64, seed: i32, t: f64) -> f64 {
    if rms == 0.0 {
        return 0.0;
    }
    let x = t / (time_scale / TIME_SCALE_PER_NODE);
    let k = x.floor();
    let s = x - k;
    let k = k as i64;
    let (s2, s3) = (s * s, s * s * s);
    let w = [
        0.5 * (-s3 + 2.0 * s2 - s),
        0.5 * (3.0 * s3 - 5.0 * s2 + 2.0),
        0.5 * (-3.0 * s3 + 4.0 * s2 + s),
        0.5 * (s3 - s2),
    ];
    let (mut sum, mut norm) = (0.0, 0.0);
    for (i, wi) in (-1..=2).zip(w) {
        sum += wi * node(seed, k + i);
        norm += wi * wi;
    }
    rms * sum / norm.sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The wind every `step` [s] for `n` steps from time 0.
    fn series(rms: f64, tau: f64, seed: i32, step: f64, n: usize) -> Vec<f64> {
        (0..n).map(|i| vertical_wind(rms, tau, seed, i as f64 * step)).collect()
    }

    #[test]
    fn statistics_match_the_parameters() {
        // 100 000 node spacings sampled at an eighth of one: the sampling error of the rms
        // is about 1/sqrt(2 N_nodes) = 0.2 %, that of the integral time about 0.5 %.
        let (rms, tau) = (1.0, 1800.0);
        let spacing = tau / TIME_SCALE_PER_NODE;
        let step = spacing / 8.0;
        let w = series(rms, tau, 7, step, 800_000);
        let n = w.len() as f64;
        let mean = w.iter().sum::<f64>() / n;
        let var = w.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n;
        assert!(mean.abs() < 0.02, "mean {mean}");
        assert!((var.sqrt() - rms).abs() < 0.02 * rms, "rms {}", var.sqrt());
        // The autocorrelation vanishes beyond 4 spacings (the spline's support).
        let rho = |lag: usize| {
            let m = w.len() - lag;
            (0..m).map(|i| (w[i] - mean) * (w[i + lag] - mean)).sum::<f64>() / (m as f64 * var)
        };
        let integral = (0..32).map(|l| if l == 0 { 0.5 } else { rho(l) }).sum::<f64>() * step;
        assert!((integral - tau).abs() < 0.03 * tau, "integral time {integral} s");
        assert!(rho(32).abs() < 0.01, "rho at 4 spacings {}", rho(32));
        // Extremes: near Gaussian. Over 100 000 spacings a Gaussian peaks near 4.5 rms;
        // the sum of 12 uniforms is bounded at 6; 2 rms is exceeded 4.55 % of the time.
        let peak = w.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(peak > 3.8 * rms && peak < 6.0 * rms, "peak {peak}");
        let beyond = w.iter().filter(|x| x.abs() > 2.0 * rms).count() as f64 / n;
        assert!((beyond - 0.0455).abs() < 0.005, "beyond 2 rms {beyond}");
    }

    #[test]
    fn a_function_of_the_time_alone() {
        // Common times of a 10 s and a 60 s grid, and any order of calls: the same bits.
        let fine = series(1.0, 1800.0, 3, 10.0, 6001);
        let coarse = series(1.0, 1800.0, 3, 60.0, 1001);
        for (i, c) in coarse.iter().enumerate() {
            assert_eq!(c.to_bits(), fine[6 * i].to_bits(), "t = {} s", 60 * i);
        }
        assert_eq!(vertical_wind(1.0, 1800.0, 3, 3000.0), coarse[50]);
        // Continuous across a node (the spline's knots).
        let spacing = 1800.0 / TIME_SCALE_PER_NODE;
        let (a, b) = (vertical_wind(1.0, 1800.0, 3, spacing - 1e-6), vertical_wind(1.0, 1800.0, 3, spacing));
        assert!((a - b).abs() < 1e-6, "{a} {b}");
    }

    #[test]
    fn seeds_give_different_winds_and_zero_rms_none() {
        let a = series(1.0, 1800.0, 1, 600.0, 100);
        let b = series(1.0, 1800.0, 2, 600.0, 100);
        assert!(a.iter().zip(&b).filter(|(x, y)| x != y).count() > 95);
        let c = series(2.5, 1800.0, 1, 600.0, 100);
        assert!(a.iter().zip(&c).all(|(x, y)| (2.5 * x - y).abs() < 1e-12), "scales with rms");
        assert!(series(0.0, 1800.0, 1, 600.0, 100).iter().all(|x| x.to_bits() == 0));
        assert!(vertical_wind(1.0, 1800.0, -5, -1234.5).is_finite());
    }
}
