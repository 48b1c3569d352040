//! Instantiate + initialize cost at the model level (docs/performance.md,
//! "Initialization"): `Simulation::new` for both presets
//! - with the preset's baked table: every iteration reads the serialized design-range table
//!   (`ShapeModel::preload`: checksums, postcard, into the cache) and initializes a run with
//!   another payload, free lift and launch altitude inside the design range: what the FMU's
//!   first instance in a fresh process pays, minus loading the library;
//! - with a changed geometry: R_ZP_top changed by a relative 1e-9 per iteration, so every
//!   iteration misses the cache and builds its table.
//!
//! `cargo bench -p aerobot-physics --bench init`.

use std::hint::black_box;
use std::sync::atomic::{AtomicU64, Ordering};

use aerobot_physics::shape::ShapeModel;
use aerobot_physics::simulation::{shape_table_for, Simulation};
use aerobot_physics::{Inputs, Params};
use criterion::{criterion_group, criterion_main, Criterion};

fn preset(name: &str) -> (Params, Inputs) {
    let v = testkit::preset(name, aerobot_physics::preset::Preset::from_toml).values;
    (v.params, v.inputs)
}

fn init(c: &mut Criterion) {
    let mut g = c.benchmark_group("instantiate+initialize");
    g.sample_size(10);
    for name in ["nevada", "venus"] {
        let (p, i) = preset(name);
        let (design, range) = shape_table_for(&p, &i).expect("the preset initializes");
        let bytes = ShapeModel::new(&design, &range).expect("the preset's table builds").to_bytes();
        // a Monte Carlo run: other payload, free lift and launch altitude, same design range
        let run = Params { m_payload: p.m_payload * 1.05, free_lift0: 0.3, z0: p.z0 + 500.0, ..p.clone() };
        g.bench_function(format!("{name}, baked table"), |b| {
            b.iter(|| {
                ShapeModel::preload(black_box(&bytes)).expect("the baked table reads");
                black_box(Simulation::new(&run, &i, 0.0).expect("the run initializes"))
            })
        });
        let k = AtomicU64::new(0);
        g.bench_function(format!("{name}, changed geometry"), |b| {
            b.iter(|| {
                let n = k.fetch_add(1, Ordering::Relaxed) + 1;
                let q = Params { r_zp_top: p.r_zp_top * (1.0 + 1e-9 * n as f64), ..p.clone() };
                black_box(Simulation::new(&q, &i, 0.0).expect("the changed geometry initializes"))
            })
        });
    }
    g.finish();
}

criterion_group!(benches, init);
criterion_main!(benches);
