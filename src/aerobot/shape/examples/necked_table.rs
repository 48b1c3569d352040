// Necked section of a shape table: which load columns have a necked family.
// `cargo run --release -p aerobot-shape --example necked_table [venus]`
use aerobot_shape::*;
fn main() {
    let venus = std::env::args().any(|a| a == "venus");
    let (d, r, grid) = if venus {
        let d = ShapeDesign::venus_reference();
        let r = ShapeRange::for_flight(&d, [0.32, 1.34], [0.085, 0.1], [3.0, 20.0], None);
        (d, r, [5, 2, 17])
    } else {
        let d = ShapeDesign::nevada();
        let r = ShapeRange::for_flight(&d, [0.85, 1.15], [0.13, 0.15], [0.5, 3.0], None);
        (d, r, [3, 2, 17])
    };
    let t = std::time::Instant::now();
    let m = ShapeModel::with_grid(&d, &r, grid).unwrap();
    println!("build {:.3} s, stats {:?}", t.elapsed().as_secs_f64(), m.stats());
    let bvp = m.bvp();
    for ix in 0..grid[0] {
        for iy in 0..grid[1] {
            let rho = (r.rho_diff[0].ln()
                + (r.rho_diff[1] / r.rho_diff[0]).ln() * ix as f64 / (grid[0] - 1) as f64)
                .exp();
            let mn = r.m_net[0] + (r.m_net[1] - r.m_net[0]) * iy as f64 / (grid[1] - 1) as f64;
            let g = LoadGroups { lambda: d.areal_density_zp / rho, mu: mn / rho };
            let f = bvp.necked_fold(g);
            let p = bvp.necked_path(g, 0.0, 1.02 * d.v_sp());
            println!(
                "rho_diff {rho:.3} M_net {mn:.1}: fold {:?} family {:?}",
                f.map(|s| (s.volume, s.unknowns.theta_b.to_degrees())),
                p.map(|p| (p.len(), p.last().map(|q| (q.volume, q.column))))
            );
        }
    }
}
