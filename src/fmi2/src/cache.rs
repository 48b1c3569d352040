//! A process-wide value built on first use and released when the FMU's library is unloaded
//! (`Fmi2Model::release_process_caches`, called by the destructor `export_fmi2!` registers):
//! an importer that closes one FMU and opens the next (dlclose, dlopen) then loses nothing
//! per load (tests/leak/run, docs/robustness.md).

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// A value shared by every instance of the process, released on unload. Users hold an
/// [`Arc`], so a release while an instance still uses the value (a process exiting while
/// another thread is in an FMI call) frees it only when that use ends.
pub struct ProcessCache<T> {
    cell: Mutex<Option<Arc<T>>>,
}

impl<T> ProcessCache<T> {
    pub const fn new() -> Self {
        Self { cell: Mutex::new(None) }
    }

    /// The value, built by `f` on first use (or first use after a release).
    pub fn get_or_init(&self, f: impl FnOnce() -> T) -> Arc<T> {
        // Only `take` and this fill mutate it, neither can leave it half-written: a lock
        // poisoned by a panic in `f` is still usable.
        let mut c = self.cell.lock().unwrap_or_else(|e| e.into_inner());
        Arc::clone(c.get_or_insert_with(|| Arc::new(f())))
    }

    /// Drops the process's reference (never panics: called from a library destructor).
    pub fn release(&self) {
        let taken = self.cell.lock().unwrap_or_else(|e| e.into_inner()).take();
        drop(taken);
    }
}

impl<T> Default for ProcessCache<T> {
    fn default() -> Self {
        Self::new()
    }
}

/// What an FMU's resources give every instance: the start values, the variables with
/// those start values and the GUID, and `extra`, what else the model derived from them.
pub struct Design<V, X = ()> {
    pub defaults: V,
    pub variables: Vec<model_description::Variable>,
    pub guid: String,
    pub extra: X,
}

impl<V, X> Design<V, X> {
    /// The design of the start values `defaults` whose model description is `md`.
    pub fn new(defaults: V, md: model_description::ModelDescription, extra: X) -> Self {
        Self { defaults, variables: md.variables, guid: md.guid, extra }
    }
}

/// What an FMU derives from its resources directory (a preset's start values, the
/// variables and GUID of its model description), computed once per directory and process,
/// not at every instantiation; released on unload like a [`ProcessCache`].
pub struct DesignCache<D> {
    designs: Mutex<Vec<(Option<PathBuf>, Arc<D>)>>,
}

impl<D> DesignCache<D> {
    pub const fn new() -> Self {
        Self { designs: Mutex::new(Vec::new()) }
    }

    /// The design of `resources`, built by `build` on first use.
    pub fn get(
        &self,
        resources: Option<&Path>,
        build: impl FnOnce(Option<&Path>) -> Result<D, String>,
    ) -> Result<Arc<D>, String> {
        // push and `release`'s take are the only mutations, so a lock poisoned by a panic
        // elsewhere is still usable.
        let mut designs = self.designs.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((_, d)) = designs.iter().find(|(k, _)| k.as_deref() == resources) {
            return Ok(Arc::clone(d));
        }
        let d = Arc::new(build(resources)?);
        designs.push((resources.map(Path::to_path_buf), Arc::clone(&d)));
        Ok(d)
    }

    /// Drops the process's references (never panics: called from a library destructor).
    pub fn release(&self) {
        let taken = std::mem::take(&mut *self.designs.lock().unwrap_or_else(|e| e.into_inner()));
        drop(taken);
    }
}

impl<D> Default for DesignCache<D> {
    fn default() -> Self {
        Self::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn built_once_shared_and_rebuilt_after_a_release() {
        static C: ProcessCache<Vec<u32>> = ProcessCache::new();
        let mut builds = 0;
        let a = C.get_or_init(|| {
            builds += 1;
            vec![1, 2, 3]
        });
        let b = C.get_or_init(|| {
            builds += 1;
            vec![9]
        });
        assert!(Arc::ptr_eq(&a, &b) && builds == 1);
        C.release();
        // A holder keeps its value; the cache builds a new one.
        assert_eq!(*a, vec![1, 2, 3]);
        let c = C.get_or_init(|| {
            builds += 1;
            vec![4]
        });
        assert_eq!((c.as_slice(), builds), (&[4][..], 2));
        assert_eq!(Arc::strong_count(&a), 2);
    }
}
