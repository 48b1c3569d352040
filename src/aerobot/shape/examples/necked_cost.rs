// Cost of the necked section of a table: the zero-column fold search and the family with the
// table's path step, over the design-range-like load grids (Venus 16 x 4 columns, Nevada 10 x 4).
// `cargo run --release -p aerobot-shape --example necked_cost [nevada]`
use aerobot_shape::*;
use std::time::Instant;
fn main() {
    let nevada = std::env::args().any(|a| a == "nevada");
    let (d, rho, m, nx) = if nevada {
        (ShapeDesign::nevada(), [0.580f64, 2.006], [33.6, 50.9], 10)
    } else {
        let d = ShapeDesign::venus_reference();
        (d, [0.265, 2.348], [204.1, 299.9], 16)
    };
    let bvp = Bvp::new(&d, BVP_STEPS).unwrap();
    let (mut tf, mut tp, mut n, mut pts, mut none) = (0.0, 0.0, 0, 0, 0);
    for ix in 0..nx {
        for iy in 0..4 {
            let r = (rho[0].ln() + (rho[1] / rho[0]).ln() * ix as f64 / (nx - 1) as f64).exp();
            let mn = m[0] + (m[1] - m[0]) * iy as f64 / 3.0;
            let g = LoadGroups { lambda: d.areal_density_zp / r, mu: mn / r };
            let t = Instant::now();
            let f = bvp.necked_fold(g);
            tf += t.elapsed().as_secs_f64();
            let t = Instant::now();
            let p = bvp.necked_family(
                g,
                Some(0.6 * bvp.v_max()),
                (0.15 * bvp.v_max()).max(1.02 * d.v_sp()),
                0.04,
            );
            tp += t.elapsed().as_secs_f64();
            n += 1;
            pts += p.as_ref().map_or(0, |p| p.len());
            none += usize::from(f.is_none());
        }
    }
    println!(
        "{n} columns ({none} without a family): fold {:.1} ms, family (fold + path, step 0.04 L) {:.1} ms per column, {:.1} points per column; total {:.2} s CPU",
        1e3 * tf / n as f64,
        1e3 * tp / n as f64,
        pts as f64 / n as f64,
        tp
    );
}
