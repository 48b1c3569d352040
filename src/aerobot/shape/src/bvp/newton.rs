//! The damped Newton iteration of the solves (finite-difference Jacobian, Broyden updates)
//! and the end-residual tolerance of a shape.

use crate::error::ShapeError;

/// Largest accepted end-condition residual of a shape, scaled to the geometry: the kink
/// theta(s_l) - theta_infl(s_l) [rad], the gap (r(s_l) - r_infl(s_l)) / R_ZP_top and, for a
/// volume target, (V - V_target) / R_ZP_top^3. Newton aims at 1e-13 and stops where the
/// residual no longer halves (the round-off floor of the shot, which grows with its
/// sensitivity to (beta, z_p): up to 2e-9 measured, Venus preset at 52 km); the iterate is
/// a solution when its residual is below this tolerance. A junction kink of 1e-8 rad and a
/// gap of 1e-8 R_ZP_top change the areas and the volume by about 1e-8 of their values:
/// margin 2e4 below the table's best interpolation error (2e-4 of A_top), 5 above the
/// largest round-off floor measured (docs/model-shape.md, "Convergence criteria").
pub const END_RESIDUAL_TOL: f64 = 1e-8;

/// Largest residual component; infinite when one is not finite (f64::max would drop a NaN
/// and read a failed shot as converged: found with a NaN volume accepted at a slack base).
fn norm<const N: usize>(f: &[f64; 3]) -> f64 {
    f[..N].iter().fold(0.0f64, |m, v| if v.is_finite() { m.max(v.abs()) } else { f64::INFINITY })
}

/// Step halvings of Newton's line search: a step cut to 1/1024 that still does not lower
/// the residual means the iterate is lost (a bad guess or the round-off floor), and the
/// caller (path continuation) retries with a shorter step. Failing fast matters: the path
/// ends at the fold or the conditioning limit by failing, once per halving of its step.
const LINE_SEARCH_HALVINGS: usize = 10;

/// Damped Newton iteration on N <= 3 unknowns: finite-difference Jacobian, updated by
/// Broyden's rank-one formula while that converges fast.
pub(crate) fn newton<const N: usize>(
    x: [f64; N],
    f: impl FnMut(&[f64; N]) -> Result<[f64; N], ShapeError>,
    stage: &'static str,
    warm: &mut Option<Jacobian>,
) -> Result<[f64; N], ShapeError> {
    let mut f = f;
    let was_warm = warm.is_some();
    let r = newton_inner(x, &mut f, stage, warm);
    if r.is_err() {
        *warm = None;
        if was_warm {
            // the handed-in Jacobian may have led out of the domain (a slack base, say):
            // start again from the guess with finite differences, as a cold solve does
            return newton_inner(x, &mut f, stage, warm);
        }
    }
    r
}

/// Jacobian of a solve, handed to the next solve of a continuation (path points, table
/// nodes of one column): the unknowns move little between them.
pub(crate) type Jacobian = [[f64; 3]; 3];

fn newton_inner<const N: usize>(
    mut x: [f64; N],
    mut f: impl FnMut(&[f64; N]) -> Result<[f64; N], ShapeError>,
    stage: &'static str,
    warm: &mut Option<Jacobian>,
) -> Result<[f64; N], ShapeError> {
    const TOL: f64 = 1e-13;
    let pad = |v: [f64; N]| {
        let mut o = [0.0; 3];
        o[..N].copy_from_slice(&v);
        o
    };
    let mut fx = pad(f(&x)?);
    // residual history: a residual that no longer halves within 3 iterations has reached
    // the round-off floor of the shot (ill-conditioned near the wrap of the film around the
    // SP): stop there instead of iterating on
    let mut hist = [f64::INFINITY; 3];
    // a Jacobian handed in from the previous solve replaces the first finite differences
    let mut jac = warm.unwrap_or([[0.0; 3]; 3]);
    let mut refresh = warm.is_none();
    for it in 0..50 {
        let n0 = norm::<N>(&fx);
        if n0 < TOL {
            *warm = Some(jac);
            return Ok(x);
        }
        if it >= 6 && n0 > 0.5 * hist[it % 3] {
            if n0 <= END_RESIDUAL_TOL {
                *warm = Some(jac);
                return Ok(x);
            }
            return Err(ShapeError::NoConvergence {
                stage,
                detail: format!("stalled at x = {x:?}, residual {n0:e}"),
            });
        }
        hist[it % 3] = n0;
        // forward differences far from the root, central ones close to it (where the
        // forward-difference error would stall the iteration near the fold); between
        // them Broyden's rank-one update, kept while it halves the residual at full step
        // (one shot per iteration instead of N + 1 or 2 N + 1)
        let central = n0 < 1e-8;
        let fresh = refresh;
        if refresh {
            for j in 0..N {
                let h = if central { 1e-5 } else { 1e-7 } * x[j].abs().max(1.0);
                let mut xp = x;
                xp[j] += h;
                let fp = pad(f(&xp)?);
                let (fm, den) = if central {
                    let mut xm = x;
                    xm[j] -= h;
                    (pad(f(&xm)?), 2.0 * h)
                } else {
                    (fx, h)
                };
                for i in 0..N {
                    jac[i][j] = (fp[i] - fm[i]) / den;
                }
            }
        }
        let dx = solve_lin::<N>(jac, fx).ok_or_else(|| ShapeError::NoConvergence {
            stage,
            detail: format!("singular Jacobian at x = {x:?}"),
        })?;
        let mut t = 1.0;
        let mut accepted = false;
        for _ in 0..LINE_SEARCH_HALVINGS {
            let mut xn = x;
            for i in 0..N {
                xn[i] -= t * dx[i];
            }
            if let Ok(fnew) = f(&xn) {
                let fnew = pad(fnew);
                if norm::<N>(&fnew) < n0 || norm::<N>(&fnew) < TOL {
                    // Broyden: jac += (df - jac dx) dx^T / |dx|^2 with the step taken
                    let mut st = [0.0; 3];
                    let mut ss = 0.0;
                    for i in 0..N {
                        st[i] = xn[i] - x[i];
                        ss += st[i] * st[i];
                    }
                    if ss > 0.0 {
                        for i in 0..N {
                            let js: f64 = (0..N).map(|k| jac[i][k] * st[k]).sum();
                            let c = (fnew[i] - fx[i] - js) / ss;
                            for k in 0..N {
                                jac[i][k] += c * st[k];
                            }
                        }
                    }
                    refresh = t < 1.0 || norm::<N>(&fnew) > 0.5 * n0;
                    x = xn;
                    fx = fnew;
                    accepted = true;
                    break;
                }
            }
            t *= 0.5;
        }
        if !accepted {
            if !fresh {
                // a handed-in or updated Jacobian led nowhere: finite differences here
                refresh = true;
                continue;
            }
            // at round-off level a non-decreasing residual is convergence, not failure
            if n0 <= END_RESIDUAL_TOL {
                *warm = Some(jac);
                return Ok(x);
            }
            return Err(ShapeError::NoConvergence {
                stage,
                detail: format!("line search failed at x = {x:?}, residual {n0:e}"),
            });
        }
    }
    if norm::<N>(&fx) <= END_RESIDUAL_TOL {
        *warm = Some(jac);
        return Ok(x);
    }
    Err(ShapeError::NoConvergence { stage, detail: format!("50 iterations, x = {x:?}, residual {fx:?}") })
}

/// Gaussian elimination with partial pivoting (N <= 3).
fn solve_lin<const N: usize>(mut a: [[f64; 3]; 3], mut b: [f64; 3]) -> Option<[f64; N]> {
    for c in 0..N {
        let p = (c..N).max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))?;
        if a[p][c] == 0.0 || !a[p][c].is_finite() {
            return None;
        }
        a.swap(c, p);
        b.swap(c, p);
        for i in c + 1..N {
            let m = a[i][c] / a[c][c];
            let row_c = a[c];
            for (aik, ack) in a[i][c..N].iter_mut().zip(&row_c[c..N]) {
                *aik -= m * ack;
            }
            b[i] -= m * b[c];
        }
    }
    let mut x = [0.0; N];
    for i in (0..N).rev() {
        let mut s = b[i];
        for k in i + 1..N {
            s -= a[i][k] * x[k];
        }
        x[i] = s / a[i][i];
    }
    Some(x)
}
