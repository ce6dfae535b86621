//! Reading JSON with messages that say where and what: the document parser that names
//! the place of a failure (`legs[2].lower.inertia`), and `deserialize_with` readers of
//! fixed-length number lists that say how many numbers there were.
//!
//! Architecture Invariant: knows no robot types (generic over what it reads); it imports
//! nothing from the crate.

use serde::Deserialize;
use serde::de::{DeserializeOwned, Error as _};

/// Parse JSON text, skipping a UTF-8 byte-order mark; on failure return where in the
/// document it failed (`legs[2].lower.inertia`, `None` at the top level) with the error.
///
/// # Errors
/// The place and the `serde_json` error.
pub fn parse_json_with_path<T: DeserializeOwned>(
    text: &str,
) -> Result<T, (Option<String>, serde_json::Error)> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut de = serde_json::Deserializer::from_str(text);
    let value = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        let path = (path != ".").then_some(path);
        (path, e.into_inner())
    })?;
    de.end().map_err(|e| (None, e))?;
    Ok(value)
}

/// Deserialize exactly `N` numbers, saying how many there were otherwise (serde's own
/// message for too many is "trailing characters").
pub(crate) fn exact<'de, D, const N: usize>(d: D) -> Result<[f64; N], D::Error>
where
    D: serde::Deserializer<'de>,
{
    let v = Vec::<f64>::deserialize(d)?;
    let n = v.len();
    v.try_into()
        .map_err(|_| D::Error::custom(format!("expected {N} numbers, got {n}")))
}

/// Deserialize a list of `[x, y, z]` points, naming a point of the wrong length.
pub(crate) fn exact_points<'de, D>(d: D) -> Result<Vec<[f64; 3]>, D::Error>
where
    D: serde::Deserializer<'de>,
{
    let v = Vec::<Vec<f64>>::deserialize(d)?;
    v.into_iter()
        .enumerate()
        .map(|(i, p)| {
            let n = p.len();
            p.try_into().map_err(|_| {
                D::Error::custom(format!(
                    "point [{i}]: expected 3 numbers [x, y, z], got {n}"
                ))
            })
        })
        .collect()
}
