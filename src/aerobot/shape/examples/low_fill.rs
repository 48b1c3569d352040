// Below the BVP's floor (docs/model-shape.md "Necked regime"): outputs from full inflation
// down to V_SP for one Nevada load (the table, the bridge, the necked regime), and the cost
// of eval above the floor, in the bridge and in the necked regime.
// cargo run --release -p aerobot-shape --example low_fill
use aerobot_shape::*;
use std::time::Instant;
fn main() {
    let d = ShapeDesign::nevada();
    let r = ShapeRange::for_flight(&d, [0.85, 1.15], [0.13, 0.15], [0.5, 3.0], None);
    let m = ShapeModel::new(&d, &r).unwrap();
    let l = ShapeLoad { v_total: 1.0, rho_atm: 1.0, rho_zp_gas: 0.14, m_sp_gas: 1.5, g: 9.79 };
    let v_floor = m.v_min(&l).unwrap();
    println!(
        "V_max {:.3} m3, V_SP {:.3} m3, floor {:.3} m3 ({:.3} V_max)",
        m.v_max(),
        d.v_sp(),
        v_floor,
        v_floor / m.v_max()
    );
    println!("necked range {:?} m3", m.necked_range(&l).unwrap());
    println!("  V [m3]  regime                A_top  A_side  r_max  height  l_zp   nodes [m2]");
    for k in 0..=12 {
        let v = d.v_sp() + (m.v_max() - d.v_sp()) * (12 - k) as f64 / 12.0;
        let o = m.eval(&ShapeLoad { v_total: v, ..l }).unwrap();
        println!(
            "{v:8.3}  {:20}  {:5.2}  {:6.2}  {:5.3}  {:6.3}  {:5.3}  {:.2?}",
            format!("{:?}", o.regime),
            o.a_top,
            o.a_side,
            o.r_max,
            o.height,
            o.l_zp,
            o.node_area
        );
    }
    let [v_nb, v_nt] = m.necked_range(&l).unwrap().expect("a necked section");
    for (lab, v) in [
        ("table", 0.5 * (v_floor + m.v_max())),
        ("bridge", 0.5 * (v_floor + v_nt)),
        ("necked", 0.5 * (v_nt + v_nb)),
    ] {
        let t = Instant::now();
        let mut acc = 0.0;
        for i in 0..1_000_000 {
            acc += m.eval(&ShapeLoad { v_total: v + 1e-7 * (i % 100) as f64, ..l }).unwrap().a_side;
        }
        println!("eval {lab}: {:?} per call ({acc:.1})", t.elapsed() / 1_000_000);
    }
}
