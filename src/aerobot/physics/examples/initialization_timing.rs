//! Timing of `Simulation::new` (nearly all of it the shape table): median of 5 builds with
//! a fresh geometry each (R_ZP_top changed by 1e-9 relative, so the process-wide cache
//! misses), and median of 5 with the preset geometry once its table is cached. A
//! measurement, not a test (docs/model-shape.md, "Initialization"):
//!
//! `cargo run --release -p aerobot-physics --example initialization_timing`

use aerobot_physics::simulation::Simulation;
use aerobot_physics::{Inputs, Params};

fn preset(name: &str) -> (Params, Inputs) {
    let v = testkit::preset(name, aerobot_physics::preset::Preset::from_toml).values;
    (v.params, v.inputs)
}

fn main() {
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    for (name, z0) in [("nevada", None), ("venus", None), ("venus", Some(52000.0)), ("venus", Some(62000.0))]
    {
        let (mut p, i) = preset(name);
        if let Some(z) = z0 {
            p.z0 = z;
            p.free_lift0 = 0.0;
        }
        let time = |p: &Params| {
            let t = std::time::Instant::now();
            Simulation::new(p, &i, 0.0).unwrap_or_else(|e| panic!("{name}: {e}"));
            t.elapsed().as_secs_f64()
        };
        let fresh: Vec<f64> = (1..=5)
            .map(|k| {
                let q =
                    Params { r_zp_top: p.r_zp_top * (1.0 + 1e-9 * (k as f64 + p.z0 * 1e-3)), ..p.clone() };
                time(&q)
            })
            .collect();
        time(&p);
        let cached: Vec<f64> = (0..5).map(|_| time(&p)).collect();
        println!(
            "{name} z0 = {} m: fresh geometry median {:.3} s (min {:.3}), cached table median {:.1} us",
            p.z0,
            median(fresh.clone()),
            fresh.iter().cloned().fold(f64::INFINITY, f64::min),
            1e6 * median(cached)
        );
    }
}
