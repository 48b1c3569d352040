//! The shape table's key, its serialized form and the process-wide cache
//! (docs/model-shape.md, "Key, serialized table, cache").
//!
//! The table depends on the inflated geometry, the two films' areal densities, the RK4
//! step count and the load range it was built for; not on payload, fittings, free lift,
//! launch altitude or optics, which enter the shape only through the load groups
//! (rho_diff, M_net) at run time. A table serves a model whose key is equal and whose
//! requested [`ShapeRange`] lies inside the table's.

use crate::design::ShapeDesign;
use crate::error::ShapeError;
use crate::table::{ShapeModel, ShapeRange, Table, BVP_STEPS};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::sync::{Arc, Mutex};

/// Version of the serialized table layout and of the solver that fills it: a table of
/// another version is rejected (rebuilt), never reinterpreted. 2: the necked section; 3: the
/// shooting carries the unit tangent instead of theta; 4: the paths on 32 RK4 steps (3 and 4:
/// the same layout, other values); 5: each necked column keeps its slack family's fold (the
/// transition); 6: the necked families on 32 RK4 steps (other values); 7: a shape's regime
/// as one enumeration instead of five flags.
pub const TABLE_FORMAT_VERSION: u32 = 7;

/// Leading bytes of a serialized table.
const MAGIC: &[u8; 8] = b"AEROSHP\0";

/// The parameters a shape table depends on (besides its load range).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TableKey {
    pub format: u32,
    pub bvp_steps: u32,
    /// The design without what the table does not depend on: payload and fittings zero.
    pub envelope: ShapeDesign,
}

impl TableKey {
    pub fn of(design: &ShapeDesign) -> Self {
        Self {
            format: TABLE_FORMAT_VERSION,
            bvp_steps: BVP_STEPS as u32,
            envelope: ShapeDesign { m_payload: 0.0, m_fittings: 0.0, ..design.clone() },
        }
    }

    /// SHA-256 of the key's fields (bit patterns of the f64s, the envelope's in declaration
    /// order; payload and fittings are not part of it).
    pub fn hash(&self) -> [u8; 32] {
        let mut h = Sha256::new();
        h.update(self.format.to_le_bytes());
        h.update(self.bvp_steps.to_le_bytes());
        let e = &self.envelope;
        for v in
            [e.r_sp, e.r_zp_top, e.r_zp_bottom, e.cone_half_angle, e.areal_density_zp, e.areal_density_sp]
        {
            h.update(v.to_bits().to_le_bytes());
        }
        h.finalize().into()
    }
}

/// SHA-256 of a table's key ([`TableKey::hash`]) and its range (the f64 bit patterns;
/// `v_min` as a flag and its bits): what a saved simulation records beside the design and
/// range it stores, so that a restore checks them before it looks up or rebuilds a table.
/// A table build takes seconds, so bytes that were altered there (a corrupt or hostile
/// state behind a valid outer checksum) are refused at once instead of building the table
/// of whatever the altered numbers say.
pub fn seal(design: &ShapeDesign, range: &ShapeRange) -> [u8; 32] {
    let mut h = Sha256::new();
    h.update(TableKey::of(design).hash());
    for v in [range.rho_diff[0], range.rho_diff[1], range.m_net[0], range.m_net[1]] {
        h.update(v.to_bits().to_le_bytes());
    }
    match range.v_min {
        None => h.update([0u8]),
        Some(v) => {
            h.update([1u8]);
            h.update(v.to_bits().to_le_bytes());
        }
    }
    h.finalize().into()
}

impl ShapeRange {
    /// True when this range contains `other` (same v_min rule): a table built for `self`
    /// serves `other`.
    pub fn covers(&self, other: &ShapeRange) -> bool {
        let inside = |a: [f64; 2], b: [f64; 2]| a[0] <= b[0] && b[1] <= a[1];
        inside(self.rho_diff, other.rho_diff) && inside(self.m_net, other.m_net) && self.v_min == other.v_min
    }
}

fn bad(reason: String) -> ShapeError {
    ShapeError::BadTable { reason }
}

/// Tables built or loaded in this process, newest last (at most CACHE_MAX), each marked
/// whether it was preloaded (baked).
static CACHE: Mutex<Vec<(TableKey, Arc<Table>, bool)>> = Mutex::new(Vec::new());
/// A preloaded table serves a request whose range bounds agree with its own to this
/// relative tolerance: the range is computed from the atmosphere (exp, powf), whose last
/// bits may differ between the platform that baked the table and the one that runs it.
const BAKED_RANGE_RTOL: f64 = 1e-9;
/// Distinct tables kept (a few hundred kB each).
const CACHE_MAX: usize = 16;

impl ShapeModel {
    /// The table's key.
    pub fn key(&self) -> TableKey {
        TableKey::of(&self.t.bvp.design)
    }

    /// True when `self` and `other` use the same table (one allocation).
    pub fn shares_table_with(&self, other: &ShapeModel) -> bool {
        Arc::ptr_eq(&self.t, &other.t)
    }

    /// [`ShapeModel::new`] through the process-wide cache: a table of the same key and
    /// range is reused (shared by `Arc`, no build); otherwise one is built
    /// and kept for later models.
    pub fn shared(design: &ShapeDesign, range: &ShapeRange) -> Result<Self, ShapeError> {
        let key = TableKey::of(design);
        if let Some(t) = lookup(&key, range) {
            design.validate()?;
            return Ok(Self { design: design.clone(), t });
        }
        // built outside the lock: other keys do not wait for this one; an instance that
        // built the same table meanwhile put it in first, and that one is shared
        let m = Self::new(design, range)?;
        let t = insert(m.key(), &m.t, false);
        Ok(Self { t, ..m })
    }

    /// Puts this model's table into the process-wide cache (e.g. one read by
    /// [`ShapeModel::from_bytes`]).
    pub fn insert_shared(&self) {
        insert(self.key(), &self.t, false);
    }

    /// Serialized table: magic, format version, key hash (SHA-256), payload length, payload
    /// (postcard), SHA-256 of the payload.
    pub fn to_bytes(&self) -> Vec<u8> {
        let payload = postcard::to_stdvec(&*self.t).expect("a shape table always serializes");
        let mut out = Vec::with_capacity(payload.len() + 84);
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&TABLE_FORMAT_VERSION.to_le_bytes());
        out.extend_from_slice(&self.key().hash());
        out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        out.extend_from_slice(&payload);
        out.extend_from_slice(&Sha256::digest(&payload));
        out
    }

    /// Reads a serialized table of any design (a table baked into an FMU, say) and puts it
    /// into the process-wide cache, checked: magic, format version, the payload's SHA-256,
    /// and the header's key hash against the key of the design inside it. Returns the
    /// table's key and range. [`ShapeModel::shared`] then uses it for a model of that key
    /// and exactly that range, and builds another table otherwise.
    pub fn preload(bytes: &[u8]) -> Result<(TableKey, ShapeRange), ShapeError> {
        let (hash, t) = parse(bytes)?;
        let key = TableKey::of(&t.bvp.design);
        if hash != key.hash() {
            return Err(bad(format!("key hash differs from the payload's key {key:?}")));
        }
        let range = t.range.clone();
        let m = Self { design: t.bvp.design.clone(), t: Arc::new(t) };
        insert(key.clone(), &m.t, true);
        Ok((key, range))
    }

    /// Reads a serialized table for `design`, checked: magic, format version, the key hash
    /// against `design`'s key, the payload's SHA-256, and that the table's range covers
    /// `range`. Any mismatch is a [`ShapeError::BadTable`] naming it (the caller then builds
    /// the table, [`ShapeModel::shared`]).
    pub fn from_bytes(design: &ShapeDesign, range: &ShapeRange, bytes: &[u8]) -> Result<Self, ShapeError> {
        design.validate()?;
        let (hash, t) = parse(bytes)?;
        let key = TableKey::of(design);
        if hash != key.hash() {
            return Err(bad(format!("built for another geometry or film (key hash differs from {key:?})")));
        }
        if TableKey::of(&t.bvp.design) != key {
            return Err(bad("payload key differs from its hash".into()));
        }
        if !t.range.covers(range) {
            return Err(bad(format!("table range {:?} does not cover the requested {range:?}", t.range)));
        }
        Ok(Self { design: design.clone(), t: Arc::new(t) })
    }
}

/// The header's key hash and the checked payload of a serialized table.
fn parse(bytes: &[u8]) -> Result<([u8; 32], Table), ShapeError> {
    let take = |at: usize, n: usize| {
        bytes.get(at..at + n).ok_or_else(|| bad(format!("truncated at byte {at} of {}", bytes.len())))
    };
    if take(0, 8)? != MAGIC {
        return Err(bad("not a shape table (magic)".into()));
    }
    let version = u32::from_le_bytes(take(8, 4)?.try_into().expect("4 bytes"));
    if version != TABLE_FORMAT_VERSION {
        return Err(bad(format!("format version {version}, this build reads {TABLE_FORMAT_VERSION}")));
    }
    let hash: [u8; 32] = take(12, 32)?.try_into().expect("32 bytes");
    let n = u64::from_le_bytes(take(44, 8)?.try_into().expect("8 bytes")) as usize;
    let payload = take(52, n)?;
    if take(52 + n, 32)? != Sha256::digest(payload).as_slice() {
        return Err(bad("payload checksum mismatch".into()));
    }
    let t: Table = postcard::from_bytes(payload).map_err(|e| bad(format!("payload: {e}")))?;
    // a payload with a valid checksum can still be inconsistent (found by fuzzing saved
    // states): refuse it instead of indexing out of bounds later
    t.check_dimensions().map_err(bad)?;
    Ok((hash, t))
}

/// Empties the process-wide cache (the library's unload, `fmi2`'s
/// `release_process_caches`): tables still in use by a model stay alive through its `Arc`.
/// Never panics.
pub fn release_cache() {
    let tables = std::mem::take(&mut *CACHE.lock().unwrap_or_else(|e| e.into_inner()));
    drop(tables);
}

/// Puts `t` into the cache unless a table of the same key and range is there already, and
/// returns the cached one (the same values: a table is a deterministic function of both).
fn insert(key: TableKey, t: &Arc<Table>, baked: bool) -> Arc<Table> {
    let mut c = CACHE.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((_, u, _)) = c.iter().find(|(k, u, _)| *k == key && (Arc::ptr_eq(u, t) || u.range == t.range))
    {
        return u.clone();
    }
    // baked tables are kept: evict the oldest built one
    if c.len() >= CACHE_MAX {
        if let Some(i) = c.iter().position(|e| !e.2) {
            c.remove(i);
        }
    }
    c.push((key, t.clone(), baked));
    t.clone()
}

fn near(a: f64, b: f64) -> bool {
    (a - b).abs() <= BAKED_RANGE_RTOL * b.abs()
}

fn lookup(key: &TableKey, range: &ShapeRange) -> Option<Arc<Table>> {
    let c = CACHE.lock().unwrap_or_else(|e| e.into_inner());
    let baked_match = |t: &Table| {
        let (a, b) = (&t.range, range);
        a.v_min == b.v_min
            && (0..2).all(|i| near(a.rho_diff[i], b.rho_diff[i]) && near(a.m_net[i], b.m_net[i]))
    };
    c.iter()
        .rev()
        // The same range, not merely a covering one: a wider table interpolates differently,
        // and an instance's numbers must not depend on which instances ran before it. A
        // baked table is there from the start, so matching it within the tolerance is no
        // such dependence.
        .find(|(k, t, baked)| k == key && (t.range == *range || (*baked && baked_match(t))))
        .map(|(_, t, _)| t.clone())
}
