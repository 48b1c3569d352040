// The necked low-fill family of one load (docs/model-shape.md "Necked regime"):
// `cargo run --release -p aerobot-shape --example necked [venus]`.
use aerobot_shape::*;
fn main() {
    let venus = std::env::args().any(|a| a == "venus");
    let (d, load) = if venus {
        let d = ShapeDesign::venus_reference();
        (d, ShapeLoad { v_total: 1.0, rho_atm: 0.9, rho_zp_gas: 0.08, m_sp_gas: 10.0, g: 8.87 })
    } else {
        (
            ShapeDesign::nevada(),
            ShapeLoad { v_total: 1.0, rho_atm: 1.0, rho_zp_gas: 0.14, m_sp_gas: 1.5, g: 9.8 },
        )
    };
    let bvp = Bvp::new(&d, BVP_STEPS).unwrap();
    let g = LoadGroups::new(&d, &load).unwrap();
    println!(
        "V_max {:.3} V_SP {:.3} fold of the paper's family {:?}",
        bvp.v_max(),
        d.v_sp(),
        bvp.fold_volume(g)
    );
    let t = std::time::Instant::now();
    let path = bvp.necked_path(g, bvp.v_max(), 1.05 * d.v_sp()).expect("necked family");
    println!("{} points in {:.1} ms", path.len(), t.elapsed().as_secs_f64() * 1e3);
    for s in &path {
        println!(
            "V {:8.3} c {:.3} s_l {:.3} theta_b {:5.1} z_p {:9.2} curv_err {:+.1e} over {:+.1e} clear {:.3} A_top {:.3} A_side {:.3} nodes {:.3?} h {:.3}",
            s.volume,
            s.column,
            s.unknowns.s_l,
            s.unknowns.theta_b.to_degrees(),
            s.unknowns.z_p,
            s.curvature_err,
            s.overshoot,
            s.sp_clearance,
            s.output.a_top,
            s.output.a_side,
            s.output.node_area,
            s.output.height
        );
    }
}
