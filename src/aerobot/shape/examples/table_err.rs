use aerobot_shape::*;
use std::time::Instant;
fn main() {
    let mode = std::env::args().nth(1).unwrap_or_default();
    let venus = mode == "venus";
    // The Simulation's widest span at the launch state (simulation.rs SHAPE_SPAN), preset
    // designs: loads are drawn in (ln rho_diff, M_net) with the gas/air density ratio.
    let wide = match mode.as_str() {
        "nevada-wide" => Some((
            ShapeDesign::nevada(),
            [0.6234551421517605, 1.763973253993638],
            [37.26697432964359, 46.85386316712795],
            [0.124, 0.152],
        )),
        "venus-wide" => Some((
            ShapeDesign::venus(),
            [0.2739906190111314, 1.6845180536421913],
            [228.32948450423788, 288.06092937397386],
            [0.082, 0.1],
        )),
        // the design ranges (src/aerobot/physics/src/design_range.rs, the presets' parameters;
        // printed by `cargo test --release -p aerobot-physics --test design_range -- --nocapture`)
        "nevada-design" => Some((
            ShapeDesign::nevada(),
            [0.5628595792729166, 2.006056928430373],
            [33.633158204295206, 52.61821002662132],
            [0.124, 0.152],
        )),
        "venus-design" => Some((
            ShapeDesign::venus(),
            [0.256815421726196, 2.3481157894488094],
            [204.97424855079856, 309.2567989797026],
            [0.082, 0.1],
        )),
        _ => None,
    };
    if let Some(w) = wide {
        return run_wide(w);
    }
    let (d, range, rho_atm, ratio, msp) = if venus {
        // presets/venus.toml: 52-62 km, rho_atm 1.28-0.34 kg/m3, helium/CO2 density ratio
        // 0.092, SP helium 4.6-15.7 kg (docs/venus-sizing.md section 6), with margins
        let d = ShapeDesign::venus_reference();
        let r = ShapeRange::for_flight(&d, [0.32, 1.34], [0.085, 0.1], [3.0, 20.0], None);
        (d, r, [0.32, 1.34], [0.085, 0.1], [3.0, 20.0])
    } else {
        let d = ShapeDesign::nevada();
        let r = ShapeRange::for_flight(&d, [0.85, 1.15], [0.13, 0.15], [0.5, 3.0], None);
        (d, r, [0.85, 1.15], [0.13, 0.15], [0.5, 3.0])
    };
    println!("range {:?}", range);
    let t = Instant::now();
    let grid: Vec<usize> = std::env::args().skip(2).map(|s| s.parse().unwrap()).collect();
    let m = if grid.len() == 3 {
        ShapeModel::with_grid(&d, &range, [grid[0], grid[1], grid[2]])
    } else {
        ShapeModel::new(&d, &range)
    }
    .unwrap();
    println!(
        "init {:?}, v_min {:.3} v_max {:.3} stats {:?}",
        t.elapsed(),
        m.v_min_all(),
        m.v_max(),
        m.stats()
    );
    // off-grid points
    let mut maxe = [0.0f64; 7];
    let mut worst = String::new();
    let mut n = 0;
    let mut seed = 12345u64;
    let mut rnd = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let t2 = Instant::now();
    for _ in 0..150 {
        let ra = rho_atm[0] + (rho_atm[1] - rho_atm[0]) * rnd();
        let rz = ra * (ratio[0] + (ratio[1] - ratio[0]) * rnd());
        let ms = msp[0] + (msp[1] - msp[0]) * rnd();
        let f = rnd();
        let mut load = ShapeLoad { v_total: 1.0, rho_atm: ra, rho_zp_gas: rz, m_sp_gas: ms, g: 9.8 };
        let vmin = m.v_min(&load).unwrap();
        let v = vmin + (m.v_max() - vmin) * f;
        load.v_total = v;
        let a = m.eval(&load).unwrap();
        let b = match m.solve_direct(&load) {
            Ok(b) => b.output,
            Err(e) => {
                println!("direct ERR {e}");
                continue;
            }
        };
        n += 1;
        let e = errors(&a, &b);
        for k in 0..7 {
            if e[k].abs() > maxe[k] {
                maxe[k] = e[k].abs();
                worst = format!("{worst}\n{k} at V {v:.3} f {f:.3} rd {:.3} {:?}", ra - rz, e);
            }
        }
    }
    println!("direct solves {n} in {:?}", t2.elapsed());
    print_errors("max abs err:", &maxe);
    println!("worst {worst}");
    let load = ShapeLoad {
        v_total: 0.5 * (m.v_min_all() + m.v_max()),
        rho_atm: rho_atm[0] * 1.01,
        rho_zp_gas: rho_atm[0] * ratio[0] * 1.01,
        m_sp_gas: msp[0] * 1.01,
        g: 9.8,
    };
    let t3 = Instant::now();
    let mut acc = 0.0;
    for i in 0..1_000_000 {
        let mut l = load;
        l.v_total += 1e-7 * (i % 100) as f64;
        acc += m.eval(&l).unwrap().a_side;
    }
    println!("eval {:?} per call ({acc})", t3.elapsed() / 1_000_000);
}

/// Table against direct solves over a (rho_diff, M_net) range: 150 random states, the fill
/// uniform between the table's floor and V_max; gap states (the stand-in) are counted apart.
fn run_wide((d, rd, mn, ratio): (ShapeDesign, [f64; 2], [f64; 2], [f64; 2])) {
    let range = ShapeRange { rho_diff: rd, m_net: mn, v_min: None };
    let grid: Vec<usize> = std::env::args().skip(2).map(|s| s.parse().unwrap()).collect();
    let grid = if grid.len() == 3 { [grid[0], grid[1], grid[2]] } else { ShapeModel::default_grid(&range) };
    println!("range {range:?}, grid {grid:?}");
    let t = Instant::now();
    let m = ShapeModel::with_grid(&d, &range, grid).unwrap();
    println!(
        "init {:?}, v_min_all {:.3} v_max {:.3} stats {:?}",
        t.elapsed(),
        m.v_min_all(),
        m.v_max(),
        m.stats()
    );
    let mut seed = 12345u64;
    let mut rnd = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut maxe = [0.0f64; 7];
    let (mut n, mut bridged, mut gap_err) = (0, 0, 0);
    let mut worst = String::new();
    // the same without the densest quarter of the range (the light-load conditioning limit)
    let mut inner = [0.0f64; 7];
    for _ in 0..150 {
        let rdiff = (rd[0].ln() + (rd[1] / rd[0]).ln() * rnd()).exp();
        let q = ratio[0] + (ratio[1] - ratio[0]) * rnd();
        // rho_atm - rho_zp = rdiff with rho_zp = q rho_atm
        let rho_atm = rdiff / (1.0 - q);
        let rho_zp = q * rho_atm;
        let m_net = mn[0] + (mn[1] - mn[0]) * rnd();
        let m_sp_gas = m_net - d.m_net(0.0, rho_zp);
        let f = rnd();
        if m_sp_gas < 0.0 {
            continue; // a corner of (rho_diff, M_net) no gas ratio of the range reaches
        }
        let mut load = ShapeLoad { v_total: 1.0, rho_atm, rho_zp_gas: rho_zp, m_sp_gas, g: 9.8 };
        let vmin = m.v_min(&load).unwrap();
        load.v_total = vmin + (m.v_max() - vmin) * f;
        let a = m.eval(&load).unwrap();
        if a.regime == Regime::StandIn(StandIn::Gap) {
            bridged += 1;
        }
        let b = match m.solve_direct(&load) {
            Ok(b) => b.output,
            Err(ShapeError::BranchGap { .. }) => {
                gap_err += 1;
                continue;
            }
            Err(e) => {
                println!("direct ERR {e}");
                continue;
            }
        };
        n += 1;
        let e = errors(&a, &b);
        if rdiff <= 0.75 * rd[1] {
            for k in 0..7 {
                inner[k] = inner[k].max(e[k].abs());
            }
        }
        if e[0].abs() > maxe[0] {
            worst = format!(
                "A_top {:.3e} at rho_diff {rdiff:.4}, M_net {m_net:.2}, V {:.2} (floor {vmin:.2})",
                e[0], load.v_total
            );
        }
        for k in 0..7 {
            maxe[k] = maxe[k].max(e[k].abs());
        }
    }
    println!("worst {worst}");
    print_errors("rho_diff <= 0.75 max:", &inner);
    println!("direct solves {n}, in the branch gap {gap_err} (the table's gap stand-in {bridged})");
    print_errors("max abs err:", &maxe);
}

/// Table minus direct: A_top, A_side, the four node areas [m2], beta [deg].
fn errors(a: &ShapeOutput, b: &ShapeOutput) -> [f64; 7] {
    let (na, nb) = (a.node_area, b.node_area);
    [
        a.a_top - b.a_top,
        a.a_side - b.a_side,
        na[0] - nb[0],
        na[1] - nb[1],
        na[2] - nb[2],
        na[3] - nb[3],
        (a.beta - b.beta).to_degrees(),
    ]
}

fn print_errors(label: &str, e: &[f64; 7]) {
    println!(
        "{label} A_top {:.2e} A_side {:.2e} nodes {:.2e} {:.2e} {:.2e} {:.2e} beta(deg) {:.2e}",
        e[0], e[1], e[2], e[3], e[4], e[5], e[6]
    );
}
