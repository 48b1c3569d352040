//! A design point's start values baked into an FMU (`resources/start-values.bin`): the
//! values `fmu-build` parsed and checked, in postcard, so that the binary carries no
//! preset parser. An FMU without the file starts from its model's built-in defaults.

use std::path::Path;

use serde::de::DeserializeOwned;
use serde::Serialize;

/// The file in an FMU's `resources/` that holds its start values.
pub const FILE: &str = "start-values.bin";

/// The bytes of [`FILE`] for `values`.
pub fn encode<V: Serialize>(values: &V) -> Vec<u8> {
    postcard::to_stdvec(values).expect("plain values serialize")
}

/// The values in the bytes of a [`FILE`], checked by `check` (the model's own ranges).
pub fn decode<V: DeserializeOwned>(
    bytes: &[u8],
    check: impl FnOnce(&V) -> Result<(), String>,
) -> Result<V, String> {
    let (values, rest) = postcard::take_from_bytes::<V>(bytes).map_err(|e| e.to_string())?;
    if !rest.is_empty() {
        return Err(format!("{} bytes after the start values", rest.len()));
    }
    check(&values)?;
    Ok(values)
}

/// The start values of an instance: those baked in `resources` (checked by `check`), or
/// the built-in defaults when the FMU has none (or the importer gave no resource location).
pub fn read<V: DeserializeOwned + Default>(
    resources: Option<&Path>,
    check: impl FnOnce(&V) -> Result<(), String>,
) -> Result<V, String> {
    let values =
        crate::uri::read_resource(resources, FILE, "design point's start values", |b| decode(b, check))?;
    Ok(values.unwrap_or_default())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn positive(x: &f64) -> Result<(), String> {
        if *x > 0.0 {
            Ok(())
        } else {
            Err(format!("{x} is not positive"))
        }
    }

    #[test]
    fn values_round_trip_and_are_checked() {
        assert_eq!(decode(&encode(&2.5f64), positive), Ok(2.5));
        assert!(decode(&encode(&-1.0f64), positive).unwrap_err().contains("not positive"));
        let mut bytes = encode(&2.5f64);
        bytes.push(0);
        assert!(decode(&bytes, positive).unwrap_err().contains("1 bytes after"));
    }

    #[test]
    fn without_a_file_the_defaults() {
        assert_eq!(read::<f64>(None, positive), Ok(0.0));
        let dir = std::env::temp_dir().join(format!("fmi2-start-values-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        assert_eq!(read::<f64>(Some(&dir), positive), Ok(0.0));
        std::fs::write(dir.join(FILE), encode(&3.0f64)).unwrap();
        assert_eq!(read::<f64>(Some(&dir), positive), Ok(3.0));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
