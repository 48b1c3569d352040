//! Models whose variables are a `model_description` table of [`Entry`]s over a value struct:
//! the typed fmi2Get/Set functions written once, through the entries' accessors, and the
//! value-reference index built once per process.
//!
//! A model implements [`TableModel`] (what reading and writing means for it: outputs to
//! bring up to date, checks and clamps) and puts `fmi2::table_get_set!();` into its
//! `impl Fmi2Model`.

use model_description::{Access, Causality, Entry, Value, VrIndex};

use crate::cache::ProcessCache;
use crate::model::SetOutcome;

/// A model's variable table and its value-reference index (built on first use, released
/// with the process's caches).
pub struct Table<V: 'static> {
    entries: fn() -> &'static [Entry<V>],
    index: ProcessCache<VrIndex>,
}

impl<V> Table<V> {
    /// The table `entries` returns; its value references must be unique (the table
    /// crates' tests run `check_table`).
    pub const fn new(entries: fn() -> &'static [Entry<V>]) -> Self {
        Self { entries, index: ProcessCache::new() }
    }

    /// The row of value reference `vr`.
    pub fn row(&self, vr: u32) -> Option<usize> {
        let entries = self.entries;
        self.index.get_or_init(|| VrIndex::new(entries()).expect("unique value references")).get(vr)
    }

    /// The entry of value reference `vr`, or the error naming it.
    pub fn entry(&self, vr: u32) -> Result<&'static Entry<V>, String> {
        self.row_entry(vr).map(|(_, e)| e)
    }

    /// The row and the entry of value reference `vr`, or the error naming it.
    pub fn row_entry(&self, vr: u32) -> Result<(usize, &'static Entry<V>), String> {
        self.row(vr)
            .map(|row| (row, &(self.entries)()[row]))
            .ok_or_else(|| format!("unknown value reference {vr}"))
    }

    /// Releases the index (from `Fmi2Model::release_process_caches`).
    pub fn release(&self) {
        self.index.release();
    }
}

/// A model whose variables are the rows of a [`Table`].
pub trait TableModel {
    type Values: 'static;

    /// The model's table (a `static`, whose index lives as long as the process's caches).
    const TABLE: &'static Table<Self::Values>;

    /// The values the entries read.
    fn values(&self) -> &Self::Values;

    /// Called before the output in `row` of [`TABLE`](Self::TABLE) is read: brings it up to
    /// date (a model may bring up more, or only what that output needs).
    fn update_outputs(&mut self, _row: usize) -> Result<(), String> {
        Ok(())
    }

    /// Sets `e` to `value` (the layer has checked its type and that it may be set now),
    /// usually through [`Entry::set`].
    fn write(&mut self, e: &'static Entry<Self::Values>, value: Value) -> Result<SetOutcome, String>;
}

/// The entry of `vr`, brought up to date if it is an output.
fn prepare_read<M: TableModel>(m: &mut M, vr: u32) -> Result<&'static Entry<M::Values>, String> {
    let (row, e) = M::TABLE.row_entry(vr)?;
    if e.causality == Causality::Output {
        m.update_outputs(row)?;
    }
    Ok(e)
}

/// The value of variable `vr`.
pub fn read<M: TableModel>(m: &mut M, vr: u32) -> Result<Value, String> {
    let e = prepare_read(m, vr)?;
    Ok(e.get(m.values()))
}

/// The String variable `vr`, borrowed from the values (no copy).
pub fn read_str<M: TableModel>(m: &mut M, vr: u32) -> Result<&str, String> {
    let e = prepare_read(m, vr)?;
    match e.access {
        Access::String { get, .. } => Ok(get(m.values())),
        _ => Err(format!("vr {vr} ({}): not a String", e.name)),
    }
}

/// Sets variable `vr` to `value` through [`TableModel::write`].
pub fn write<M: TableModel>(m: &mut M, vr: u32, value: Value) -> Result<SetOutcome, String> {
    let e = M::TABLE.entry(vr)?;
    m.write(e, value)
}

/// The typed get and set methods of `Fmi2Model`, for a [`TableModel`]: use inside the
/// model's `impl Fmi2Model`.
#[macro_export]
macro_rules! table_get_set {
    () => {
        fn get_real(&mut self, vr: u32) -> Result<f64, String> {
            $crate::table::read(self, vr)?.into_real(vr)
        }
        fn set_real(&mut self, vr: u32, value: f64) -> Result<$crate::SetOutcome, String> {
            $crate::table::write(self, vr, $crate::model_description::Value::Real(value))
        }
        fn get_integer(&mut self, vr: u32) -> Result<i32, String> {
            $crate::table::read(self, vr)?.into_integer(vr)
        }
        fn set_integer(&mut self, vr: u32, value: i32) -> Result<$crate::SetOutcome, String> {
            $crate::table::write(self, vr, $crate::model_description::Value::Integer(value))
        }
        fn get_boolean(&mut self, vr: u32) -> Result<bool, String> {
            $crate::table::read(self, vr)?.into_boolean(vr)
        }
        fn set_boolean(&mut self, vr: u32, value: bool) -> Result<$crate::SetOutcome, String> {
            $crate::table::write(self, vr, $crate::model_description::Value::Boolean(value))
        }
        fn get_string(&mut self, vr: u32) -> Result<&str, String> {
            $crate::table::read_str(self, vr)
        }
        fn set_string(&mut self, vr: u32, value: &str) -> Result<$crate::SetOutcome, String> {
            $crate::table::write(self, vr, $crate::model_description::Value::String(value.to_string()))
        }
    };
}
