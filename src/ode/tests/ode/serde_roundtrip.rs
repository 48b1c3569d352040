//! Serialisation round trip (JSON and a binary format) and bit-identical continuation.

use ode::{Dopri5, Options};

use crate::{lorenz, Res};

/// Bit patterns of everything observable.
fn fingerprint<const N: usize>(d: &Dopri5<N>) -> Vec<u64> {
    let mut v =
        vec![d.t().to_bits(), d.t_prev().to_bits(), d.h().to_bits(), d.n_eval(), d.n_accept(), d.n_reject()];
    v.extend(d.y().iter().map(|x| x.to_bits()));
    v.extend(d.y_prev().iter().map(|x| x.to_bits()));
    for k in 1..8 {
        let t = d.t_prev() + (d.t() - d.t_prev()) * k as f64 / 8.0;
        v.extend(d.dense(t).iter().map(|x| x.to_bits()));
    }
    let o = d.options();
    v.extend([o.rtol, o.h_max, o.h_init, o.h_min, o.safety, o.fac_min, o.fac_max, o.beta].map(f64::to_bits));
    v.extend(o.atol.iter().map(|x| x.to_bits()));
    v.push(o.max_steps_per_call);
    v
}

fn continue_run(mut d: Dopri5<3>) -> Vec<u64> {
    let mut out = Vec::new();
    for k in 1..=20 {
        d.integrate_to(&mut lorenz, 3.0 + 0.05 * k as f64).unwrap();
        out.extend(fingerprint(&d));
    }
    out
}

/// `restored`, read back from `d`'s serialization, is `d` to the bit and continues as `d` does.
fn assert_restored(d: Dopri5<3>, restored: Dopri5<3>) {
    assert_eq!(fingerprint(&d), fingerprint(&restored));
    assert_eq!(continue_run(d), continue_run(restored));
}

fn mid_run() -> Dopri5<3> {
    let mut o = Options::new(1e-9, [1e-9, 2e-9, 3e-9]);
    o.h_max = f64::INFINITY; // must survive JSON too
    o.h_min = -0.0 + 0.0; // +0.0
    let mut d = Dopri5::with_options(0.0, [1.0, 1.0, -0.0], o);
    d.integrate_to(&mut lorenz, 3.0).unwrap();
    // A step that ends inside (not on) the target, so dense data and FSAL are non-trivial.
    d.step(&mut lorenz, f64::INFINITY).unwrap();
    d.step(&mut lorenz, f64::INFINITY).unwrap();
    d.restart(d.t(), *d.y());
    d.step(&mut lorenz, f64::INFINITY).unwrap();
    d
}

#[test]
fn json_round_trip_is_bit_exact_and_continues_identically() {
    let d = mid_run();
    let json = serde_json::to_string(&d).unwrap();
    let e: Dopri5<3> = serde_json::from_str(&json).unwrap();
    assert_eq!(e.options().h_max, f64::INFINITY);
    // Re-serialising gives the same text.
    assert_eq!(serde_json::to_string(&e).unwrap(), json);
    assert_restored(d, e);
}

#[test]
fn binary_round_trip_is_bit_exact_and_continues_identically() {
    let d = mid_run();
    let bytes = postcard::to_stdvec(&d).unwrap();
    let e: Dopri5<3> = postcard::from_bytes(&bytes).unwrap();
    assert_restored(d, e);
}

#[test]
fn round_trip_before_first_step_and_for_other_sizes() {
    // Fresh integrator (FSAL invalid, h = 0): continuing after the round trip is identical.
    let d = Dopri5::new(0.0, [1.0, 2.0, 3.0], 1e-6, [1e-8; 3]);
    let e: Dopri5<3> = serde_json::from_str(&serde_json::to_string(&d).unwrap()).unwrap();
    assert_eq!(continue_run(d), continue_run(e));

    // N = 15 and N = 0 compile and round-trip.
    let mut big = Dopri5::<15>::new(0.0, [1.0; 15], 1e-6, [1e-8; 15]);
    let mut f = |_t: f64, y: &[f64; 15], dy: &mut [f64; 15]| -> Res {
        for i in 0..15 {
            dy[i] = -(i as f64 + 1.0) * 0.1 * y[i] + y[(i + 1) % 15] * 0.01;
        }
        Ok(())
    };
    big.integrate_to(&mut f, 0.7).unwrap();
    let b2: Dopri5<15> = postcard::from_bytes(&postcard::to_stdvec(&big).unwrap()).unwrap();
    assert_eq!(fingerprint(&big), fingerprint(&b2));
    let zero = Dopri5::<0>::new(0.0, [], 1e-6, []);
    let z2: Dopri5<0> = serde_json::from_str(&serde_json::to_string(&zero).unwrap()).unwrap();
    assert_eq!(fingerprint(&zero), fingerprint(&z2));
}

#[test]
fn wrong_size_is_a_deserialisation_error_not_a_panic() {
    let d = Dopri5::new(0.0, [1.0, 2.0, 3.0], 1e-6, [1e-8; 3]);
    let json = serde_json::to_string(&d).unwrap();
    assert!(serde_json::from_str::<Dopri5<2>>(&json).is_err());
    assert!(serde_json::from_str::<Dopri5<4>>(&json).is_err());
    let bytes = postcard::to_stdvec(&d).unwrap();
    assert!(postcard::from_bytes::<Dopri5<3>>(&bytes[..bytes.len() - 3]).is_err());
}

#[test]
fn clone_continues_identically() {
    let d = mid_run();
    assert_eq!(continue_run(d.clone()), continue_run(d));
}
