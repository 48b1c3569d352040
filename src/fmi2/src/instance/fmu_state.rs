//! FMU states: fmi2GetFMUstate, fmi2SetFMUstate, fmi2FreeFMUstate and their serialization
//! (the envelope itself is in `serial.rs`).

use super::{call, in_slice, instance_ref, out_slice, Inner};
use crate::ffi::*;
use crate::machine::Func;
use crate::model::Fmi2Model;
use crate::serial::{self, Layer};

const STATE_MAGIC: u64 = 0x464d_4932_5354_4154; // "FMI2STAT"

/// What an `fmi2FMUstate` points to.
pub(crate) struct FmuState<S> {
    magic: u64,
    layer: Layer,
    model: S,
    /// The serialized bytes, computed by `fmi2SerializedFMUstateSize`.
    bytes: Option<Vec<u8>>,
}

/// The position in `states` of the state behind handle `s`.
fn find_state<S>(states: &[Box<FmuState<S>>], s: fmi2FMUstate) -> Result<usize, String> {
    states.iter().position(|b| std::ptr::eq(&**b, s.cast::<FmuState<S>>())).ok_or_else(|| {
        format!(
            "FMUstate {s:p} is not an FMU state of this instance (already freed, or never returned by it)"
        )
    })
}

/// The state behind handle `s`, which must be one of `states`.
fn state_mut<S>(states: &mut [Box<FmuState<S>>], s: fmi2FMUstate) -> Result<&mut FmuState<S>, String> {
    if s.is_null() {
        return Err("FMUstate is NULL".into());
    }
    let st = &mut states[find_state(states, s)?];
    debug_assert_eq!(st.magic, STATE_MAGIC);
    Ok(st)
}

impl<M: Fmi2Model> Inner<M> {
    /// Store `layer` and `model` into `*slot`: a new state if `*slot` is NULL, else the state
    /// it points to (which must be one of ours).
    fn store_state(&mut self, slot: &mut fmi2FMUstate, layer: Layer, model: M::State) -> Result<(), String> {
        if slot.is_null() {
            let mut b = Box::new(FmuState { magic: STATE_MAGIC, layer, model, bytes: None });
            // The handle is the box's address: stable while the box is in `states`.
            *slot = (&mut *b as *mut FmuState<M::State>).cast();
            self.states.push(b);
        } else {
            let st = state_mut(&mut self.states, *slot)?;
            st.layer = layer;
            st.model = model;
            st.bytes = None;
        }
        Ok(())
    }
}

/// `fmi2GetFMUstate`: the model's state and the layer's (time, call-sequence state, flags).
///
/// # Safety
/// `fmu_state` NULL or pointing to NULL or to a state from this instance.
pub unsafe fn get_fmu_state<M: Fmi2Model>(c: fmi2Component, fmu_state: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: NULL or a valid, writable handle slot (the function's contract).
    let slot = unsafe { fmu_state.as_mut() };
    // SAFETY: `c` is NULL or a live handle of this model (the function's contract).
    let inst = unsafe { instance_ref::<M>(c) };
    call::<M>(inst, Func::GetFMUstate, format_args!("fmi2GetFMUstate"), |_, inner| {
        let slot = slot.ok_or("the FMUstate pointer is NULL")?;
        let model = inner.model.get_state();
        let layer = inner.lay;
        inner.store_state(slot, layer, model)?;
        Ok(fmi2OK)
    })
}

/// `fmi2SetFMUstate`: restores the model, the time and the call-sequence state saved.
///
/// # Safety
/// `c` NULL or a live handle of this model; `fmu_state` anything (a handle that is not a
/// state of this instance is detected and refused).
pub unsafe fn set_fmu_state<M: Fmi2Model>(c: fmi2Component, fmu_state: fmi2FMUstate) -> fmi2Status {
    // SAFETY: `c` is NULL or a live handle of this model (the function's contract).
    let inst = unsafe { instance_ref::<M>(c) };
    call::<M>(inst, Func::SetFMUstate, format_args!("fmi2SetFMUstate({fmu_state:p})"), |_, inner| {
        // Split borrows: the saved state (in `states`) is read while the model is written.
        let Inner { model, lay, states, .. } = inner;
        let st = state_mut(states, fmu_state)?;
        model.set_state(&st.model);
        *lay = st.layer;
        Ok(fmi2OK)
    })
}

/// `fmi2FreeFMUstate`: `*fmu_state` NULL is ignored; set to NULL after freeing.
///
/// # Safety
/// `fmu_state` NULL or pointing to NULL or to a state of this instance.
pub unsafe fn free_fmu_state<M: Fmi2Model>(c: fmi2Component, fmu_state: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: NULL or a valid, writable handle slot (the function's contract).
    let slot = unsafe { fmu_state.as_mut() };
    // SAFETY: `c` is NULL or a live handle of this model (the function's contract).
    let inst = unsafe { instance_ref::<M>(c) };
    call::<M>(inst, Func::FreeFMUstate, format_args!("fmi2FreeFMUstate"), |_, inner| {
        let Some(slot) = slot.filter(|s| !s.is_null()) else {
            return Ok(fmi2OK);
        };
        let i = find_state(&inner.states, *slot)?;
        drop(inner.states.swap_remove(i));
        *slot = std::ptr::null_mut();
        Ok(fmi2OK)
    })
}

fn serialized<'a, M: Fmi2Model>(guid: &str, st: &'a mut FmuState<M::State>) -> &'a [u8] {
    if st.bytes.is_none() {
        let mut model_bytes = Vec::new();
        M::serialize_state(&st.model, &mut model_bytes);
        st.bytes = Some(serial::encode(guid, &st.layer, &model_bytes));
    }
    st.bytes.as_deref().unwrap_or(&[])
}

/// `fmi2SerializedFMUstateSize`.
///
/// # Safety
/// `size` NULL (refused) or writable.
pub unsafe fn serialized_fmu_state_size<M: Fmi2Model>(
    c: fmi2Component,
    fmu_state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    // SAFETY: NULL or writable (the function's contract).
    let size = unsafe { size.as_mut() };
    // SAFETY: `c` is NULL or a live handle of this model (the function's contract).
    let inst = unsafe { instance_ref::<M>(c) };
    call::<M>(
        inst,
        Func::SerializedFMUstateSize,
        format_args!("fmi2SerializedFMUstateSize({fmu_state:p})"),
        |_, inner| {
            let size = size.ok_or("size is NULL")?;
            let Inner { guid, states, .. } = inner;
            *size = serialized::<M>(guid, state_mut(states, fmu_state)?).len();
            Ok(fmi2OK)
        },
    )
}

/// `fmi2SerializeFMUstate`.
///
/// # Safety
/// `serialized_state` NULL (refused) or writable for `size` bytes.
pub unsafe fn serialize_fmu_state<M: Fmi2Model>(
    c: fmi2Component,
    fmu_state: fmi2FMUstate,
    serialized_state: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    let out = if serialized_state.is_null() {
        Err("serializedState is NULL".to_string())
    } else {
        // SAFETY: non-NULL and writable for `size` bytes (the function's contract).
        unsafe { out_slice("serializedState", "size", serialized_state.cast::<u8>(), size) }
    };
    // SAFETY: `c` is NULL or a live handle of this model (the function's contract).
    let inst = unsafe { instance_ref::<M>(c) };
    call::<M>(
        inst,
        Func::SerializeFMUstate,
        format_args!("fmi2SerializeFMUstate({fmu_state:p}, size = {size})"),
        |_, inner| {
            let out = out?;
            let Inner { guid, states, .. } = inner;
            let bytes = serialized::<M>(guid, state_mut(states, fmu_state)?);
            if out.len() < bytes.len() {
                return Err(format!(
                "size = {size} is smaller than the serialized state ({} bytes, from fmi2SerializedFMUstateSize)",
                bytes.len()
            ));
            }
            for (slot, &b) in out.iter_mut().zip(bytes) {
                slot.write(b);
            }
            Ok(fmi2OK)
        },
    )
}

/// `fmi2DeSerializeFMUstate`: corrupt, truncated or foreign bytes give fmi2Error.
///
/// # Safety
/// `serialized_state` readable for `size` bytes; `fmu_state` NULL (refused) or pointing to
/// NULL or to a state of this instance.
pub unsafe fn deserialize_fmu_state<M: Fmi2Model>(
    c: fmi2Component,
    serialized_state: *const fmi2Byte,
    size: usize,
    fmu_state: *mut fmi2FMUstate,
) -> fmi2Status {
    let bytes = if serialized_state.is_null() {
        Err("serializedState is NULL".to_string())
    } else {
        // SAFETY: non-NULL and readable for `size` bytes (the function's contract).
        unsafe { in_slice("serializedState", "size", serialized_state.cast::<u8>(), size) }
    };
    // SAFETY: NULL or a valid, writable handle slot (the function's contract).
    let slot = unsafe { fmu_state.as_mut() };
    // SAFETY: `c` is NULL or a live handle of this model (the function's contract).
    let inst = unsafe { instance_ref::<M>(c) };
    call::<M>(
        inst,
        Func::DeSerializeFMUstate,
        format_args!("fmi2DeSerializeFMUstate(size = {size})"),
        |_, inner| {
            let bytes = bytes?;
            let slot = slot.ok_or("the FMUstate pointer is NULL")?;
            let (layer, model_bytes) = serial::decode(bytes, &inner.guid)?;
            let model = M::deserialize_state(model_bytes).map_err(|e| format!("the model's state: {e}"))?;
            inner.store_state(slot, layer, model)?;
            Ok(fmi2OK)
        },
    )
}
