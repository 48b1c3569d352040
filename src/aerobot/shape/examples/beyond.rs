// Debug: march fixed-s_l solves past the end of Bvp::path and print the diagnostics.
use aerobot_shape::*;
fn main() {
    let d = ShapeDesign::nevada();
    let bvp = Bvp::new(&d, 200).unwrap();
    let load = ShapeLoad { v_total: 55.0, rho_atm: 1.0, rho_zp_gas: 0.1, m_sp_gas: 1.0, g: 9.8 };
    let g = LoadGroups::new(&d, &load).unwrap();
    let pr = bvp.path(g, 0.0, 0.26).unwrap();
    let n = pr.points.len();
    let (mut a, mut b) = (pr.points[n - 2].0, pr.points[n - 1].0);
    println!("L {} s2 {}", bvp.geometry().length(), bvp.geometry().s_upper_tangent());
    let ds = 0.02;
    for _ in 0..60 {
        let w = ds / (b.s_l - a.s_l);
        let guess = ShapeUnknowns {
            beta: b.beta + w * (b.beta - a.beta),
            z_p: b.z_p + w * (b.z_p - a.z_p),
            s_l: b.s_l + ds,
        };
        match bvp.solve_at_sl(g, guess) {
            Ok(s) => {
                println!("sl {:.4} {s}", s.unknowns.s_l);
                a = b;
                b = s.unknowns;
            }
            Err(e) => {
                println!("sl {:.4}: {e}", guess.s_l);
                break;
            }
        }
    }
}
