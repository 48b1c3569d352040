//! The serialized table and the process-wide cache (docs/model-shape.md, "Key, serialized
//! table, cache").
use aerobot_shape::*;

fn load(v: f64) -> ShapeLoad {
    ShapeLoad { v_total: v, rho_atm: 1.0, rho_zp_gas: 0.14, m_sp_gas: 1.5, g: 9.79 }
}

fn small(d: &ShapeDesign) -> (ShapeRange, ShapeModel) {
    let r = ShapeRange::for_flight(d, [0.9, 1.1], [0.13, 0.15], [0.5, 3.0], None);
    let m = ShapeModel::with_grid(d, &r, [2, 2, 9]).unwrap();
    (r, m)
}

#[test]
fn a_serialized_table_reads_back_identical_and_rejects_tampering() {
    let d = ShapeDesign::nevada();
    let (r, m) = small(&d);
    let bytes = m.to_bytes();
    let back = ShapeModel::from_bytes(&d, &r, &bytes).unwrap();
    for v in [40.0, 55.0, 65.0, 72.0, 80.0] {
        assert_eq!(m.eval(&load(v)).unwrap(), back.eval(&load(v)).unwrap(), "V {v}");
    }
    // payload and fittings are not part of the key: the same bytes serve another payload,
    // and the model evaluates with the new payload's M_net
    let heavier = ShapeDesign { m_payload: d.m_payload + 2.0, m_fittings: d.m_fittings - 1.0, ..d.clone() };
    let h = ShapeModel::from_bytes(&heavier, &r, &bytes).unwrap();
    assert_eq!(h.design().m_payload, heavier.m_payload);
    assert_eq!(
        h.eval(&load(60.0)).unwrap(),
        ShapeModel::with_grid(&heavier, &r, [2, 2, 9]).unwrap().eval(&load(60.0)).unwrap()
    );
    // another geometry or film: key hash
    for other in
        [ShapeDesign { r_zp_top: 2.6, ..d.clone() }, ShapeDesign { areal_density_zp: 0.11, ..d.clone() }]
    {
        let e = ShapeModel::from_bytes(&other, &r, &bytes).unwrap_err();
        assert!(e.to_string().contains("key hash"), "{e}");
    }
    // one flipped payload bit: checksum
    let mut bad = bytes.clone();
    let mid = bad.len() / 2;
    bad[mid] ^= 1;
    assert!(ShapeModel::from_bytes(&d, &r, &bad).unwrap_err().to_string().contains("checksum"));
    // another format version, truncation, a range the table does not cover
    let mut ver = bytes.clone();
    ver[8] ^= 0xff;
    assert!(ShapeModel::from_bytes(&d, &r, &ver).unwrap_err().to_string().contains("format version"));
    assert!(ShapeModel::from_bytes(&d, &r, &bytes[..bytes.len() - 1])
        .unwrap_err()
        .to_string()
        .contains("truncated"));
    let wider = ShapeRange { rho_diff: [r.rho_diff[0] * 0.9, r.rho_diff[1]], ..r.clone() };
    assert!(ShapeModel::from_bytes(&d, &wider, &bytes).unwrap_err().to_string().contains("cover"));
}

#[test]
fn models_of_one_geometry_share_one_table() {
    // a geometry no other test uses, so that the process-wide cache starts without it
    let d = ShapeDesign { r_zp_top: 2.45, ..ShapeDesign::nevada() };
    let r = ShapeRange::for_flight(&d, [0.9, 1.1], [0.13, 0.15], [0.5, 3.0], None);
    let a = ShapeModel::shared(&d, &r).unwrap();
    // another payload, the same range: the same table (payload is not in the key)
    let lighter = ShapeDesign { m_payload: 20.0, ..d.clone() };
    let b = ShapeModel::shared(&lighter, &r).unwrap();
    assert!(a.shares_table_with(&b));
    assert_eq!(b.design().m_payload, 20.0);
    // a range inside the cached one: its own table, so that an instance's numbers never
    // depend on which wider table another instance happened to build first
    let inside = ShapeRange { m_net: [r.m_net[0] + 0.5, r.m_net[1] - 0.5], ..r.clone() };
    assert!(!a.shares_table_with(&ShapeModel::shared(&d, &inside).unwrap()));
    // another film: another table
    let c = ShapeModel::shared(&ShapeDesign { areal_density_sp: 0.36, ..d.clone() }, &r).unwrap();
    assert!(!a.shares_table_with(&c));
    // a range outside the cached one: another table
    let e =
        ShapeModel::shared(&d, &ShapeRange { rho_diff: [r.rho_diff[0], r.rho_diff[1] * 1.05], ..r.clone() })
            .unwrap();
    assert!(!a.shares_table_with(&e));
}

/// Models of one geometry built at the same time in two threads share one table: both miss
/// the cache and build, and the second to finish takes the first one's (found by two
/// design-range tests that ran in parallel and each built the Venus table).
#[test]
fn models_built_concurrently_share_one_table() {
    // a geometry no other test uses
    let d = ShapeDesign { r_zp_top: 2.46, ..ShapeDesign::nevada() };
    let r = ShapeRange::for_flight(&d, [0.9, 1.1], [0.13, 0.15], [0.5, 3.0], None);
    let [a, b] = std::thread::scope(|s| {
        let h = [
            s.spawn(|| ShapeModel::shared(&d, &r).unwrap()),
            s.spawn(|| ShapeModel::shared(&d, &r).unwrap()),
        ];
        h.map(|h| h.join().unwrap())
    });
    assert!(a.shares_table_with(&b));
}
