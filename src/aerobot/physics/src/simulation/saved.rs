//! Save and restore: the serialized form of a simulation, without its shape table.

use super::*;

/// The serialized form of a [`Simulation`] (field for field [`SavedSimulation`]).
#[derive(Serialize)]
struct SimulationRef<'a> {
    params: &'a Params,
    fixed: &'a Fixed,
    shape_design: &'a ShapeDesign,
    shape_range: &'a ShapeRange,
    shape_seal: [u8; 32],
    core: &'a Core,
}

impl Serialize for Simulation {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        SimulationRef {
            params: &self.params,
            fixed: &self.fixed,
            shape_design: self.shape.design(),
            shape_range: self.shape.range(),
            shape_seal: crate::shape::seal(self.shape.design(), self.shape.range()),
            core: &self.core,
        }
        .serialize(s)
    }
}

/// A deserialized [`Simulation`] still without its shape table.
#[derive(Clone, Debug, Deserialize)]
pub struct SavedSimulation {
    params: Params,
    fixed: Fixed,
    shape_design: ShapeDesign,
    shape_range: ShapeRange,
    /// [`crate::shape::seal`] of the design and range, checked before any table work.
    shape_seal: [u8; 32],
    core: Core,
}

impl SavedSimulation {
    /// The parameters the simulation was built with.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// Whether `shape` is the table this simulation was built with (same design and range).
    pub fn fits(&self, shape: &ShapeModel) -> bool {
        shape.design() == &self.shape_design && shape.range() == &self.shape_range
    }

    /// The simulation, with `shared` as its table if it [`fits`](Self::fits), else with the
    /// table of the saved design and range from the process-wide cache
    /// ([`ShapeModel::shared`]: an instance with the same parameters has it), or rebuilt,
    /// bit-identical, from them.
    ///
    /// A design or range that does not match its seal is refused before any table work (a
    /// table build takes seconds; found by fuzz/deserialize_state, docs/robustness.md).
    pub fn restore(self, shared: Option<&Arc<ShapeModel>>) -> Result<Simulation, ShapeError> {
        if crate::shape::seal(&self.shape_design, &self.shape_range) != self.shape_seal {
            return Err(ShapeError::BadTable {
                reason: "the saved shape design and range do not match their seal (corrupt state)".into(),
            });
        }
        let shape = match shared {
            Some(t) if self.fits(t) => Arc::clone(t),
            _ => Arc::new(ShapeModel::shared(&self.shape_design, &self.shape_range)?),
        };
        Ok(Simulation {
            params: self.params,
            fixed: self.fixed,
            shape,
            core: self.core,
            env: None,
            clock: None,
            outputs: OnceLock::new(),
            short: DEFAULT_SHORT_METHOD,
            sample: None,
            air_at: None,
        })
    }
}

impl<'de> Deserialize<'de> for Simulation {
    /// Rebuilds the shape table (see [`SavedSimulation::restore`] to share one instead).
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        SavedSimulation::deserialize(d)?.restore(None).map_err(serde::de::Error::custom)
    }
}
