// Debug: look for all slack shapes at fixed s_l by Newton from a grid of guesses.
use aerobot_shape::*;
fn main() {
    let a: Vec<f64> = std::env::args().skip(1).map(|s| s.parse().unwrap()).collect();
    let d = ShapeDesign::nevada();
    let bvp = Bvp::new(&d, 400).unwrap();
    let load = ShapeLoad { v_total: 55.0, rho_atm: 1.0, rho_zp_gas: 0.1, m_sp_gas: 1.0, g: 9.8 };
    let g = LoadGroups::new(&d, &load).unwrap();
    let s_l = a[0];
    let mut found: Vec<ShapeSolution> = Vec::new();
    for ib in 0..40 {
        let beta = (62.0 + 3.0 * ib as f64).to_radians();
        for iz in 0..30 {
            let z_p = -2.0 + 0.4 * iz as f64;
            if let Ok(s) = bvp.solve_at_sl(g, ShapeUnknowns { beta, z_p, s_l }) {
                if !found.iter().any(|f| {
                    (f.unknowns.beta - s.unknowns.beta).abs() < 1e-6
                        && (f.unknowns.z_p - s.unknowns.z_p).abs() < 1e-6
                }) {
                    found.push(s);
                }
            }
        }
    }
    for s in &found {
        println!("{s} h {:.3} rmax {:.3}", s.output.height, s.output.r_max);
    }
}
