//! Property test: random linear systems y' = A y against the matrix exponential.

use ode::Dopri5;
use proptest::prelude::*;
use std::convert::Infallible;

const N: usize = 3;
type M = [[f64; N]; N];

fn mat_mul(a: &M, b: &M) -> M {
    let mut c = [[0.0; N]; N];
    for i in 0..N {
        for j in 0..N {
            for k in 0..N {
                c[i][j] += a[i][k] * b[k][j];
            }
        }
    }
    c
}

fn norm_inf(a: &M) -> f64 {
    a.iter().map(|r| r.iter().map(|v| v.abs()).sum::<f64>()).fold(0.0, f64::max)
}

/// exp(A t) by scaling and squaring with a 20-term Taylor series (‖A t / 2^s‖ ≤ 1/2):
/// truncation ~ 0.5^21/21! ≈ 1e-26, far below the integrator's error.
fn expm(a: &M, t: f64) -> M {
    let mut m = a.map(|r| r.map(|v| v * t));
    let mut s = 0;
    while norm_inf(&m) > 0.5 {
        m = m.map(|r| r.map(|v| v * 0.5));
        s += 1;
    }
    let mut e = [[0.0; N]; N];
    let mut term = [[0.0; N]; N];
    for i in 0..N {
        e[i][i] = 1.0;
        term[i][i] = 1.0;
    }
    for k in 1..=20 {
        term = mat_mul(&term, &m).map(|r| r.map(|v| v / k as f64));
        for i in 0..N {
            for j in 0..N {
                e[i][j] += term[i][j];
            }
        }
    }
    for _ in 0..s {
        e = mat_mul(&e, &e);
    }
    e
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, .. ProptestConfig::default() })]

    #[test]
    fn linear_system_matches_matrix_exponential(
        a in prop::array::uniform3(prop::array::uniform3(-0.5f64..0.5)),
        y0 in prop::array::uniform3(-1.0f64..1.0),
        t_end in 0.2f64..2.0,
        rtol_exp in 5i32..11,
    ) {
        let rtol = 10f64.powi(-rtol_exp);
        let mut f = |_t: f64, y: &[f64; N], dy: &mut [f64; N]| -> Result<(), Infallible> {
            for i in 0..N {
                dy[i] = a[i][0] * y[0] + a[i][1] * y[1] + a[i][2] * y[2];
            }
            Ok(())
        };
        let mut d = Dopri5::new(0.0, y0, rtol, [rtol; N]);
        let y = d.integrate_to(&mut f, t_end).unwrap();
        prop_assert_eq!(d.t(), t_end);
        let e = expm(&a, t_end);
        let mut err: f64 = 0.0;
        for i in 0..N {
            let exact = e[i][0] * y0[0] + e[i][1] * y0[1] + e[i][2] * y0[2];
            err = err.max((y[i] - exact).abs());
        }
        // Local errors ≤ rtol·max(|y|,1) per unit step, amplified by at most e^{‖A‖ t}.
        let scale = y0.iter().fold(1.0f64, |m, v| m.max(v.abs())) * (norm_inf(&a) * t_end).exp();
        prop_assert!(err <= 5.0 * rtol * scale, "rtol {:e}: err {:e} > 5 rtol scale {:e}", rtol, err, scale);

        // Dense output at the middle of the last step: 4th order, same bound.
        let tm = 0.5 * (d.t_prev() + d.t());
        let ym = d.dense(tm);
        let em = expm(&a, tm);
        for i in 0..N {
            let exact = em[i][0] * y0[0] + em[i][1] * y0[1] + em[i][2] * y0[2];
            prop_assert!((ym[i] - exact).abs() <= 5.0 * rtol * scale);
        }
    }
}

#[test]
fn expm_is_right_for_a_rotation() {
    let a = [[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, -0.3]];
    let e = expm(&a, 2.5);
    assert!((e[0][0] - 2.5f64.cos()).abs() < 1e-14);
    assert!((e[0][1] - 2.5f64.sin()).abs() < 1e-14);
    assert!((e[2][2] - (-0.75f64).exp()).abs() < 1e-14);
}
