//! Field-level serde helpers of the task format: a pose of exactly six numbers, exactly
//! five penalty weights (with messages that say so, instead of serde's "trailing
//! characters"), and the `skip_serializing_if` tests that keep a task's echo as short as
//! the file it came from.

use serde::Deserialize;
use serde::de::Error as _;

/// A pose of exactly six numbers (serde's own message for seven is "trailing
/// characters").
pub(crate) fn pose<'de, D: serde::Deserializer<'de>>(d: D) -> Result<[f64; 6], D::Error> {
    let v = Vec::<f64>::deserialize(d)?;
    let n = v.len();
    v.try_into().map_err(|_| {
        D::Error::custom(format!(
            "a pose is 6 numbers [px, py, pz, psi, theta, phi], got {n}"
        ))
    })
}

/// Exactly five penalty weights.
pub(crate) fn weights<'de, D: serde::Deserializer<'de>>(d: D) -> Result<[f64; 5], D::Error> {
    let v = Vec::<f64>::deserialize(d)?;
    let n = v.len();
    v.try_into().map_err(|_| {
        D::Error::custom(format!(
            "expected 5 weights [l_min, l_max, ldot_max, lddot_max, f_max], got {n}"
        ))
    })
}

pub(crate) fn is_zero_f64(v: &f64) -> bool {
    *v == 0.0
}

pub(crate) fn is_true(v: &bool) -> bool {
    *v
}

pub(crate) fn is_false(b: &bool) -> bool {
    !*b
}

pub(crate) fn is_zero(v: &u64) -> bool {
    *v == 0
}

pub(crate) fn is_zero_usize(v: &usize) -> bool {
    *v == 0
}

pub(crate) fn is_one_usize(v: &usize) -> bool {
    *v == 1
}
