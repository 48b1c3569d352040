// Discretisation error of the shooting's RK4 against 1600 steps (docs/model-shape.md,
// "Method"): four fills (0.05-0.97 of the slack range) at four Nevada and five Venus load
// corners, the largest error in A_top, A_side, a node area and beta for 50-200 steps.
// `cargo run --release -p aerobot-shape --example rk4_steps`
use aerobot_shape::*;
use std::collections::BTreeMap;

fn main() {
    let nevada = ShapeDesign::nevada();
    let venus = ShapeDesign::venus_reference();
    let corners = [
        (&nevada, 0.62, 37.3),
        (&nevada, 1.76, 37.3),
        (&nevada, 0.62, 46.9),
        (&nevada, 1.76, 46.9),
        (&venus, 0.27, 217.7),
        (&venus, 1.685, 271.7),
        (&venus, 0.9, 240.0),
        (&venus, 1.685, 217.7),
        (&venus, 0.27, 271.7),
    ];
    let mut worst = BTreeMap::<usize, [f64; 4]>::new();
    for (d, rho_diff, m_net) in corners {
        let g = LoadGroups { lambda: d.areal_density_zp / rho_diff, mu: m_net / rho_diff };
        let fine = Bvp::new(d, 1600).expect("the design is valid");
        let v_fold = match fine.fold_volume(g) {
            Ok(v) => v,
            Err(e) => {
                println!("rho_diff {rho_diff}, M_net {m_net}: {e}");
                continue;
            }
        };
        for f in [0.05, 0.35, 0.65, 0.97] {
            let v = v_fold + (fine.v_max() - v_fold) * (1.0 - f);
            let Ok(a) = fine.solve_volume(g, v) else { continue };
            for n in [50, 64, 100, 200] {
                let b = match Bvp::new(d, n).expect("the design is valid").solve_volume(g, v) {
                    Ok(b) => b,
                    Err(e) => {
                        println!("{n} steps, rho_diff {rho_diff}, M_net {m_net}, fill {f}: {e}");
                        continue;
                    }
                };
                let (a, b) = (a.output, b.output);
                let node = (0..4).map(|k| (a.node_area[k] - b.node_area[k]).abs()).fold(0.0, f64::max);
                let e =
                    [(a.a_top - b.a_top).abs(), (a.a_side - b.a_side).abs(), node, (a.beta - b.beta).abs()];
                let w = worst.entry(n).or_default();
                for k in 0..4 {
                    w[k] = w[k].max(e[k]);
                }
            }
        }
    }
    for (n, e) in worst {
        println!(
            "{n:4} steps: A_top {:.1e} m2, A_side {:.1e} m2, node {:.1e} m2, beta {:.1e} rad",
            e[0], e[1], e[2], e[3]
        );
    }
}
