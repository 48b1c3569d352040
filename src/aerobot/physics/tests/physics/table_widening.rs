//! A flight that leaves its shape table's load range: the table is rebuilt over a wider
//! range and the step goes on (docs/model.md, "Shape table range").

use aerobot_physics::simulation::SavedSimulation;

use crate::{builtin, preset, simulation};

/// Pumping without stop from the bottom of the Venus design band sinks the aerobot below
/// it, past the design-range table's densest load (at about 45 km). The step that leaves
/// the range rebuilds the table once, reports it, and the flight goes on to where the
/// pumped aerobot settles; a state saved after the widening restores with the wider
/// table and continues bit for bit.
#[test]
fn a_descent_below_the_design_range_widens_the_shape_table() {
    let (mut p, mut i) = preset("venus");
    p.z0 = 52_000.0;
    p.free_lift0 = 0.0;
    i.pump_cmd = 1.0;
    // The Venus preset's environment is its built-in one.
    let mut sim = simulation(&p, &i).expect("the preset starts");
    let before = sim.shape().range().clone();
    let mut widenings = Vec::new();
    let dt = 60.0;
    for k in 1..=(6 * 60) {
        let report =
            sim.do_step(k as f64 * dt, &i).unwrap_or_else(|e| panic!("step to {} s: {e}", k as f64 * dt));
        if let Some(w) = report.shape_table_widened {
            assert!(report.to_string().contains("left the shape table's load range"), "{report}");
            widenings.push((sim.time(), w));
            println!("widened at z = {:.0} m", sim.outputs().z);
        }
    }
    let after = sim.shape().range().clone();
    println!("widenings {widenings:?}; z after 6 h {:.0} m", sim.outputs().z);
    assert_eq!(widenings.len(), 1, "one widening: {widenings:?}");
    let (t, w) = widenings[0];
    assert_eq!(w.name, "rho_diff");
    assert!(w.value > before.rho_diff[1] && w.value < after.rho_diff[1], "{w:?} {before:?} {after:?}");
    assert_eq!(after.rho_diff[0], before.rho_diff[0]);
    assert_eq!(after.m_net, before.m_net);
    assert!(t > 3600.0, "left the range at {t} s");
    let z = sim.outputs().z;
    assert!(z < 50_000.0 && z > 40_000.0, "z after 6 h of pumping: {z} m");

    // save after the widening, restore (the table is rebuilt for the wider range) and fly
    // both one more hour
    let bytes = postcard::to_stdvec(&sim).unwrap();
    let saved: SavedSimulation = postcard::from_bytes(&bytes).unwrap();
    let mut restored = saved.restore(None).expect("the widened table rebuilds");
    restored.attach_environment(sim.environment().map(|_| builtin(&p)));
    assert_eq!(restored.shape().range(), &after);
    for k in 1..=60 {
        let t = sim.time() + dt;
        sim.do_step(t, &i).unwrap();
        restored.do_step(t, &i).unwrap();
        assert_eq!(restored.state(), sim.state(), "step {k}");
    }
}
