//! Builds the shape table over wide flight ranges (the Simulation's widest span) and
//! reports the build time and statistics: `cargo run --release -p aerobot-shape --example
//! wide [nevada|venus|case] [rho_lo rho_hi m_lo m_hi]`.
use aerobot_shape::*;
use std::time::Instant;
fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let venus = ShapeDesign::venus();
    let (d, r) = match a.first().map(|s| s.as_str()) {
        Some("venus") => {
            (venus.clone(), ShapeRange { rho_diff: [0.3, 2.6], m_net: [200.0, 310.0], v_min: None })
        }
        Some("nevada") => {
            (ShapeDesign::nevada(), ShapeRange { rho_diff: [0.6, 2.2], m_net: [20.0, 40.0], v_min: None })
        }
        _ => (
            ShapeDesign::nevada(),
            ShapeRange::for_flight(&ShapeDesign::nevada(), [0.72, 1.4], [0.125, 0.16], [0.8, 2.5], None),
        ),
    };
    let d = if a.len() >= 6 { venus.clone() } else { d };
    let r = if a.len() >= 5 {
        let p: Vec<f64> = a[1..5].iter().map(|s| s.parse().unwrap()).collect();
        ShapeRange { rho_diff: [p[0], p[1]], m_net: [p[2], p[3]], v_min: None }
    } else {
        r
    };
    println!("range {r:?}, grid {:?}", ShapeModel::default_grid(&r));
    let t = Instant::now();
    match ShapeModel::new(&d, &r) {
        Ok(m) => println!(
            "built in {:?}: v_min_all {:.3} of v_max {:.3}, {:?}",
            t.elapsed(),
            m.v_min_all(),
            m.v_max(),
            m.stats()
        ),
        Err(e) => println!("FAILED after {:?}: {e}", t.elapsed()),
    }
}
