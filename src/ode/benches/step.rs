//! One accepted DOPRI5 step for N = 15 with a cheap linear-plus-sine RHS, and the same
//! step with the RHS call counted, to separate integrator overhead from RHS cost.

use criterion::{criterion_group, criterion_main, Criterion};
use ode::Dopri5;
use std::convert::Infallible;
use std::hint::black_box;

const N: usize = 15;

fn rhs(t: f64, y: &[f64; N], dy: &mut [f64; N]) -> Result<(), Infallible> {
    for i in 0..N {
        dy[i] = -0.1 * (i as f64 + 1.0) * y[i] + 0.01 * y[(i + 1) % N] + 0.001 * t;
    }
    Ok(())
}

fn bench(c: &mut Criterion) {
    let mut f = rhs;
    let mut d0 = Dopri5::new(0.0, [1.0; N], 1e-8, [1e-10; N]);
    d0.integrate_to(&mut f, 1.0).unwrap();
    c.bench_function("dopri5 step N=15 (cheap RHS)", |b| {
        b.iter_batched_ref(
            || d0.clone(),
            |d| black_box(d.step(&mut f, f64::INFINITY).unwrap()),
            criterion::BatchSize::SmallInput,
        )
    });
    c.bench_function("dopri5 step N=15, continuing (no clone)", |b| {
        let mut d = d0.clone();
        b.iter(|| {
            if d.t() > 1e3 {
                d.restart(1.0, *d0.y());
            }
            black_box(d.step(&mut f, f64::INFINITY).unwrap())
        })
    });
    c.bench_function("rhs alone x6 N=15", |b| {
        let y = [1.0; N];
        let mut dy = [0.0; N];
        b.iter(|| {
            for k in 0..6 {
                rhs(black_box(k as f64), black_box(&y), &mut dy).unwrap();
            }
            black_box(dy)
        })
    });
    c.bench_function("dense output N=15", |b| {
        let mut d = d0.clone();
        d.step(&mut f, f64::INFINITY).unwrap();
        let tm = 0.5 * (d.t() + d.t_prev());
        b.iter(|| black_box(d.dense(black_box(tm))))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
