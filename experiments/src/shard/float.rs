//! Numbers that survive a JSON line: JSON has no NaN, so serde_json writes a NaN (an
//! unmeasured value) as `null`; these read `null` back as NaN, so a result merged from a
//! shard's line is the result the shard had.

use serde::{Deserialize, Deserializer};

/// A number, `null` as NaN (`#[serde(deserialize_with = "…::or_nan")]`).
pub fn or_nan<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// A list of numbers, each `null` as NaN.
pub fn each_or_nan<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    Ok(Vec::<Option<f64>>::deserialize(d)?
        .into_iter()
        .map(|v| v.unwrap_or(f64::NAN))
        .collect())
}

/// JSON writes an infinity as `null` too, which reads back as NaN: a value that is not
/// finite is made NaN where it is measured, so the sweep means the same before and after
/// the round trip.
pub fn finite_or_nan(v: f64) -> f64 {
    if v.is_finite() { v } else { f64::NAN }
}
