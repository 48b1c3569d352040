//! Event location on the dense output (`Dopri5::locate_event`): roots of signed event
//! functions against closed forms, the earliest of several, ties, errors, no event.

use ode::{Dopri5, Event};
use std::convert::Infallible;
use std::f64::consts::FRAC_PI_2;

use crate::oscillator;

/// y = cos t, y' = -sin t, with steps long enough to hold several roots' worth of time.
fn integrator() -> Dopri5<2> {
    Dopri5::new(0.0, [1.0, 0.0], 1e-10, [1e-12; 2])
}

/// Steps until the last step contains pi/2 (the root of cos t).
fn step_over_the_root(d: &mut Dopri5<2>) {
    while d.t() <= FRAC_PI_2 {
        d.step(&mut oscillator, 100.0).unwrap();
    }
}

/// Steps until an event of `g` is found; returns it and the number of steps taken.
fn first_event<const M: usize>(
    d: &mut Dopri5<2>,
    g: impl Fn(f64, &[f64; 2]) -> Result<[f64; M], Infallible> + Copy,
) -> Event {
    for _ in 0..10_000 {
        d.step(&mut oscillator, 100.0).unwrap();
        if let Some(e) = d.locate_event(g, 60).unwrap() {
            return e;
        }
    }
    panic!("no event before t = {}", d.t());
}

#[test]
fn a_sign_change_is_located_to_the_dense_output_accuracy() {
    let mut d = integrator();
    // cos t turns negative at pi/2.
    let e = first_event(&mut d, |_t, y| Ok([-y[0]]));
    assert_eq!(e.index, 0);
    assert!((e.t - FRAC_PI_2).abs() < 1e-8, "t = {}", e.t);
    assert!(e.t >= d.t_prev() && e.t <= d.t());
    // The located time is the upper end of the bracket: the event has happened there.
    assert!(-d.dense(e.t)[0] > 0.0);
}

#[test]
fn the_earliest_of_several_events_wins() {
    let mut d = integrator();
    // -cos t > 0 after pi/2; cos t - cos(1) ... i.e. t > 1: the second is earlier.
    let c1 = 1f64.cos();
    let e = first_event(&mut d, |_t, y| Ok([-y[0], c1 - y[0]]));
    assert_eq!(e.index, 1, "{e:?}");
    assert!((e.t - 1.0).abs() < 1e-8, "t = {}", e.t);
}

#[test]
fn a_tie_goes_to_the_lowest_index() {
    let mut d = integrator();
    let e = first_event(&mut d, |_t, y| Ok([-y[0], -2.0 * y[0]]));
    assert_eq!(e.index, 0, "{e:?}");
}

#[test]
fn no_positive_function_at_the_end_is_no_event() {
    let mut d = integrator();
    d.step(&mut oscillator, 0.5).unwrap();
    let g = |_t: f64, y: &[f64; 2]| Ok::<_, Infallible>([-y[0] - 10.0, y[1] - 10.0]);
    assert_eq!(d.locate_event(g, 60).unwrap(), None);
    // NaN is not positive either.
    assert_eq!(d.locate_event(|_, _| Ok::<_, Infallible>([f64::NAN]), 60).unwrap(), None);
}

#[test]
fn the_number_of_halvings_bounds_the_accuracy_and_the_cost() {
    let mut d = integrator();
    step_over_the_root(&mut d);
    let (ta, tb) = (d.t_prev(), d.t());
    assert!(ta < FRAC_PI_2 && tb > FRAC_PI_2, "one step over the root: [{ta}, {tb}]");
    let mut calls = 0;
    let e = d
        .locate_event(
            |_t, y| {
                calls += 1;
                Ok::<_, Infallible>([-y[0]])
            },
            4,
        )
        .unwrap()
        .unwrap();
    assert_eq!(calls, 1 + 4, "one call at the end, one per halving");
    let width = (tb - ta) / 16.0;
    assert!(e.t > FRAC_PI_2 && e.t - FRAC_PI_2 <= width * (1.0 + 1e-12), "t = {}", e.t);
}

#[test]
fn an_error_of_the_event_function_is_returned() {
    let mut d = integrator();
    step_over_the_root(&mut d);
    let mut n = 0;
    let r = d.locate_event(
        |_t, y| {
            n += 1;
            if n > 2 {
                Err("outside the domain")
            } else {
                Ok([-y[0]])
            }
        },
        60,
    );
    assert_eq!(r, Err("outside the domain"));
}

#[test]
fn cut_at_the_event_continues_from_the_located_state() {
    let mut d = integrator();
    let e = first_event(&mut d, |_t, y| Ok([-y[0]]));
    let y_e = d.dense(e.t);
    d.cut(e.t).unwrap();
    assert_eq!(d.t(), e.t);
    assert_eq!(d.y(), &y_e);
}

#[test]
fn a_time_dependent_event_function_is_evaluated_at_the_dense_time() {
    // g = t - 1 + 0 y: its root is t = 1 whatever the state; evaluated at the end of the
    // step for every bisection point it would be found at the step's start instead.
    let mut d = integrator();
    let e = first_event(&mut d, |t, y| Ok([t - 1.0 + 0.0 * y[0]]));
    assert!((e.t - 1.0).abs() < 1e-12, "t = {}", e.t);
    assert!(e.t > d.t_prev(), "located inside the step");
}
