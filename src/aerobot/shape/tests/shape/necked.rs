//! The necked low-fill regime (docs/model-shape.md "Necked regime") against an independent
//! solution of the same equations: a shooting written here from the equations alone
//! (explicit midpoint rule on 6000 steps instead of the solver's RK4 on 64, a plain Newton
//! iteration with its own finite differences, the volume, film areas and silhouette by
//! quadrature of the meridian instead of the closed forms), started 1-2 % off the solver's
//! unknowns. The areas of the two must agree to the RK4 truncation error.
use aerobot_shape::*;
use std::f64::consts::PI;

/// The independent necked shape: (theta_b, z_p, s_l) at the solver's s_b for the kink, the gap
/// and the curvature match (or, `fixed_sl`, (theta_b, z_p) at the solver's s_l).
struct Indep<'a> {
    d: &'a ShapeDesign,
    gm: &'a InflatedGeometry,
    lambda: f64,
    mu: f64,
    s_b: f64,
}

struct Shape {
    theta: f64,
    r: f64,
    curv: f64,
    volume: f64,
    a_top: f64,
    a_side: f64,
    area: f64,
}

impl Indep<'_> {
    fn fab_curv(&self, s: f64) -> f64 {
        let h = 1e-5;
        (self.gm.point(s + h).theta - self.gm.point(s - h).theta) / (2.0 * h)
    }

    fn shape(&self, theta_b: f64, z_p: f64, s_l: f64) -> Shape {
        let r_sp = self.d.r_sp;
        let c = self.s_b - PI * r_sp;
        // column tension per g rho_diff: everything below minus the air the wrapped SP displaces
        let n_fab = 20000;
        let mut a_fab = 0.0;
        for i in 0..n_fab {
            let s = (i as f64 + 0.5) * self.s_b / n_fab as f64;
            a_fab += 2.0 * PI * self.gm.point(s).r * self.s_b / n_fab as f64;
        }
        let ft = self.mu - 4.0 / 3.0 * PI * r_sp.powi(3) + self.lambda * a_fab;
        let f = |y: [f64; 4]| {
            let [th, q, r, z] = y;
            [
                -q * r * (self.lambda * th.sin() + z - z_p),
                -q * q * self.lambda * r * th.cos(),
                th.sin(),
                th.cos(),
            ]
        };
        let n = 6000;
        let h = (s_l - self.s_b) / n as f64;
        let mut y = [theta_b, 2.0 * PI * theta_b.cos() / ft, 0.0, 2.0 * r_sp + c];
        let (mut vol, mut sil, mut area, mut r_max) = (0.0, 0.0, 0.0, r_sp);
        for _ in 0..n {
            let k1 = f(y);
            let mut m = y;
            for i in 0..4 {
                m[i] += 0.5 * h * k1[i];
            }
            let k2 = f(m);
            // quadrature of the integrals at the midpoint
            vol += PI * m[2] * m[2] * m[0].cos() * h;
            sil += 2.0 * m[2] * m[0].cos() * h;
            area += 2.0 * PI * m[2] * h;
            for i in 0..4 {
                y[i] += h * k2[i];
            }
            r_max = r_max.max(y[2]);
        }
        let curv = f(y)[0];
        // the taut apex: the fabricated meridian above s_l, shifted to the free end
        let l = self.gm.length();
        let m = 20000;
        let hs = (l - s_l) / m as f64;
        for i in 0..m {
            let p = self.gm.point(s_l + (i as f64 + 0.5) * hs);
            vol += PI * p.r * p.r * p.theta.cos() * hs;
            sil += 2.0 * p.r * p.theta.cos() * hs;
            area += 2.0 * PI * p.r * hs;
            r_max = r_max.max(p.r);
        }
        r_max = r_max.max(self.gm.point(self.gm.s_widest().max(s_l)).r);
        Shape {
            theta: y[0],
            r: y[2],
            curv,
            volume: 4.0 / 3.0 * PI * r_sp.powi(3) + vol,
            a_top: PI * r_max * r_max,
            a_side: PI * r_sp * r_sp + sil,
            area,
        }
    }

    /// Newton on x = (theta_b, z_p, s_l) (the first `n` of them).
    fn solve(&self, mut x: [f64; 3], n: usize) -> [f64; 3] {
        let res = |x: &[f64; 3]| {
            let s = self.shape(x[0], x[1], x[2]);
            let p = self.gm.point(x[2]);
            [s.theta - p.theta, s.r - p.r, s.curv - self.fab_curv(x[2])]
        };
        for _ in 0..40 {
            let f0 = res(&x);
            if f0[..n].iter().all(|v| v.abs() < 1e-11) {
                break;
            }
            let mut j = [[0.0; 3]; 3];
            for k in 0..n {
                let hk = 1e-7 * x[k].abs().max(1.0);
                let mut xp = x;
                xp[k] += hk;
                let mut xm = x;
                xm[k] -= hk;
                let (fp, fm) = (res(&xp), res(&xm));
                for i in 0..n {
                    j[i][k] = (fp[i] - fm[i]) / (2.0 * hk);
                }
            }
            // Cramer's rule (n = 2 or 3)
            let dx = solve_small(j, f0, n);
            // halve the step until the residual falls
            let norm = |f: &[f64; 3]| f[..n].iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let mut t = 1.0;
            for _ in 0..30 {
                let mut xn = x;
                for k in 0..n {
                    xn[k] -= t * dx[k];
                }
                let fnew = res(&xn);
                if norm(&fnew) < norm(&f0) {
                    x = xn;
                    break;
                }
                t *= 0.5;
            }
        }
        x
    }
}

fn det3(m: [[f64; 3]; 3]) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

fn solve_small(mut j: [[f64; 3]; 3], mut f: [f64; 3], n: usize) -> [f64; 3] {
    if n == 2 {
        j[2] = [0.0, 0.0, 1.0];
        j[0][2] = 0.0;
        j[1][2] = 0.0;
        f[2] = 0.0;
    }
    let d = det3(j);
    let mut out = [0.0; 3];
    for k in 0..3 {
        let mut m = j;
        for i in 0..3 {
            m[i][k] = f[i];
        }
        out[k] = det3(m) / d;
    }
    out
}

fn check(d: &ShapeDesign, load: ShapeLoad) {
    let bvp = Bvp::new(d, BVP_STEPS).unwrap();
    let g = LoadGroups::new(d, &load).unwrap();
    let path = bvp.necked_path(g, bvp.v_max(), 1.2 * d.v_sp()).expect("a necked family");
    // every point is a solution: end conditions met, physical, volume falling along the path
    for w in path.windows(2) {
        assert!(w[1].volume < w[0].volume, "{} then {}", w[0].volume, w[1].volume);
    }
    let lr = bvp.geometry().r_top();
    for s in &path {
        assert!(s.theta_err.abs() < 1e-8 && s.r_err.abs() < 1e-8 * lr, "{s:?}");
        assert!(s.overshoot <= 1e-8 * lr && s.sp_clearance >= -1e-8 * lr && s.f_tension > 0.0);
    }
    assert!(path.last().unwrap().volume < 1.25 * d.v_sp(), "reaches near V_SP");
    let fold = path
        .iter()
        .position(|s| s.curvature_err.abs() < 1e-9 && s.column == 0.0)
        .expect("the zero-column fold");
    // the zero-column fold, two points of the growing column and one with the edge moving up
    let mut picks = vec![fold, fold + (path.len() - fold) / 3, fold + 2 * (path.len() - fold) / 3];
    if fold > 0 {
        picks.push(fold / 2);
    }
    let a_scale = bvp.geometry().area();
    for &i in &picks {
        let s = &path[i];
        let u = s.unknowns;
        let ind = Indep { d, gm: bvp.geometry(), lambda: g.lambda, mu: g.mu, s_b: u.s_b };
        let n = if s.column == 0.0 && i < fold { 2 } else { 3 };
        let x = ind
            .solve([u.theta_b * 0.98, u.z_p * 1.05 + 0.05 * lr, u.s_l * (1.0 - 0.002 * (n - 2) as f64)], n);
        let sh = ind.shape(x[0], x[1], x[2]);
        let o = &s.output;
        let a_bubble = o.node_area[2] + o.node_area[3];
        let tol = 2e-5 * a_scale;
        assert!((sh.volume - s.volume).abs() < 2e-5 * bvp.v_max(), "V {} vs {}", sh.volume, s.volume);
        assert!((sh.a_top - o.a_top).abs() < tol, "A_top {} vs {} at V {}", sh.a_top, o.a_top, s.volume);
        assert!((sh.a_side - o.a_side).abs() < tol, "A_side {} vs {}", sh.a_side, o.a_side);
        assert!((sh.area - a_bubble).abs() < tol, "bubble film {} vs {}", sh.area, a_bubble);
        assert!((x[2] - u.s_l).abs() < 1e-4 * lr, "s_l {} vs {}", x[2], u.s_l);
        println!(
            "V {:.3} c {:.3}: |dA_top| {:.1e} |dA_side| {:.1e} |dA_bubble| {:.1e} |dV| {:.1e} m2/m3",
            s.volume,
            s.column,
            (sh.a_top - o.a_top).abs(),
            (sh.a_side - o.a_side).abs(),
            (sh.area - a_bubble).abs(),
            (sh.volume - s.volume).abs()
        );
    }
}

#[test]
fn necked_nevada_agrees_with_an_independent_solution() {
    check(
        &ShapeDesign::nevada(),
        ShapeLoad { v_total: 1.0, rho_atm: 1.0, rho_zp_gas: 0.14, m_sp_gas: 1.5, g: 9.8 },
    );
}

#[test]
fn necked_venus_agrees_with_an_independent_solution() {
    check(
        &ShapeDesign::venus_reference(),
        ShapeLoad { v_total: 1.0, rho_atm: 0.9, rho_zp_gas: 0.08, m_sp_gas: 10.0, g: 8.87 },
    );
}

/// The film's material is where it was fabricated: node 1 holds the SP film and the ZP
/// material of the wrap and the column, the four film masses sum to both films, node 2 (the
/// SP exposed to ZP gas) is empty.
#[test]
fn necked_masses_and_nodes() {
    let d = ShapeDesign::nevada();
    let bvp = Bvp::new(&d, BVP_STEPS).unwrap();
    let load = ShapeLoad { v_total: 1.0, rho_atm: 1.0, rho_zp_gas: 0.14, m_sp_gas: 1.5, g: 9.8 };
    let g = LoadGroups::new(&d, &load).unwrap();
    let path = bvp.necked_path(g, bvp.v_max(), 1.2 * d.v_sp()).unwrap();
    let total = d.m_sp_film() + d.m_zp_film().unwrap();
    for s in &path {
        let o = s.output;
        assert_eq!(o.node_area[1], 0.0);
        assert!((o.node_area[0] - d.a_sp()).abs() < 1e-12);
        assert!(o.node_area[2] > 0.0 && o.node_area[3] > 0.0);
        let m: f64 = o.node_film_mass.iter().sum();
        assert!((m - total).abs() < 1e-9 * total, "{m} vs {total}");
        assert!(o.height > 2.0 * d.r_sp + s.column);
        assert!(o.a_top >= PI * d.r_sp * d.r_sp * (1.0 - 1e-12));
    }
}
