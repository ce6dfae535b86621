//! The task file's `refine` key: the local refinement after the swarm, a small-step
//! CMA-ES from the swarm's best points (`false`: off; absent or `true`: on with
//! [`default_refine`]; an object: keys overriding those defaults, e.g.
//! `{"evaluations": 5000, "sigma": 0.01}`; its `seed` is replaced by the task's `seed`).
//!
//! [`RefineSettings`] is the file format; the planner maps it onto the generic
//! `cmaes::Settings`, so a change inside the optimiser does not change the format.

use std::borrow::Cow;

use schemars::{JsonSchema, Schema, SchemaGenerator, json_schema};
use serde::{Deserialize, Serialize};

use crate::error::{TaskError, invalid};

/// Default `refine.evaluations`, per basin: 3000. Every basin's run of 2000 stopped on
/// its budget, still improving; 3000 lowered the seeds-1–10 median and worst seed of all
/// 13 uniform-clock shipped tasks, for 18 % more evaluations per plan at most
/// (docs/log/planner.md, "Refinement budget 3000 per basin"). It was 2000, chosen before
/// the multi-basin refinement.
pub const DEFAULT_REFINE_EVALUATIONS: u64 = 3000;

/// Whether and how to refine the swarm's best point.
#[derive(Debug, Clone, PartialEq)]
pub enum RefineSpec {
    /// `"refine": false`: the swarm's best point is the plan.
    Off,
    /// CMA-ES with these settings.
    On(RefineSettings),
}

impl Default for RefineSpec {
    fn default() -> Self {
        RefineSpec::On(default_refine())
    }
}

/// `refine` as an object: the CMA-ES of the refinement. Every step size and tolerance is
/// relative to the box width of the decision vector.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct RefineSettings {
    /// Objective evaluations per run, the start's included (≥ 1).
    pub evaluations: u64,
    /// Initial step, a fraction of each coordinate's box width, in `(0, 1]`.
    pub sigma: f64,
    /// Population size (≥ 2); `None` = the standard `4 + ⌊3 ln d⌋`.
    pub population: Option<usize>,
    /// Stop when the step (box-relative) falls below this (≥ 0).
    pub tol_x: f64,
    /// Stop when the recent best and worst costs differ by less than this, relatively
    /// (≥ 0).
    pub tol_fun: f64,
    /// Seed of the generator; replaced by the task's `seed` when planning.
    pub seed: u64,
}

/// The strategy's own defaults before the planner's ([`default_refine`] starts from
/// them): 3000 evaluations, a step of 5 %, the standard population, `tol_x` 1e-10,
/// `tol_fun` 1e-12.
impl Default for RefineSettings {
    fn default() -> Self {
        RefineSettings {
            evaluations: 3000,
            sigma: 0.05,
            population: None,
            tol_x: 1e-10,
            tol_fun: 1e-12,
            seed: 0,
        }
    }
}

/// The default refinement: [`DEFAULT_REFINE_EVALUATIONS`] per basin from a step of 2 % of
/// each coordinate's box width (the step chosen by the measurement in
/// docs/log/planner.md, section "Local refinement").
pub fn default_refine() -> RefineSettings {
    RefineSettings {
        evaluations: DEFAULT_REFINE_EVALUATIONS,
        sigma: 0.02,
        ..RefineSettings::default()
    }
}

/// `false`, `true` or a [`RefineSettings`] object, as [`RefineSpec`]'s `Deserialize` reads.
impl JsonSchema for RefineSpec {
    fn schema_name() -> Cow<'static, str> {
        "RefineSpec".into()
    }

    fn json_schema(generator: &mut SchemaGenerator) -> Schema {
        json_schema!({
            "description": "`false`: no refinement; `true`: the default one; an object: keys over the defaults.",
            "anyOf": [
                { "type": "boolean" },
                generator.subschema_for::<RefineSettings>(),
            ],
        })
    }
}

impl Serialize for RefineSpec {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            RefineSpec::Off => s.serialize_bool(false),
            RefineSpec::On(o) => o.serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for RefineSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error as _;
        let v = serde_json::Value::deserialize(d)?;
        match v {
            serde_json::Value::Bool(false) => Ok(RefineSpec::Off),
            serde_json::Value::Bool(true) => Ok(RefineSpec::default()),
            serde_json::Value::Object(given) => {
                let mut merged =
                    serde_json::to_value(default_refine()).map_err(D::Error::custom)?;
                if let serde_json::Value::Object(m) = &mut merged {
                    m.extend(given);
                }
                serde_json::from_value(merged)
                    .map(RefineSpec::On)
                    .map_err(|e| D::Error::custom(format!("refine: {e}")))
            }
            other => Err(D::Error::custom(format!(
                "refine: expected false, true or {{\"evaluations\": .., \"sigma\": ..}}, got {other}"
            ))),
        }
    }
}

impl RefineSettings {
    /// Check every field, naming it as `refine.<field>`.
    ///
    /// # Errors
    /// [`TaskError::Invalid`] naming the first offending field.
    pub fn validate(&self) -> Result<(), TaskError> {
        let bad =
            |setting: &str, problem: String| Err(invalid(&format!("refine.{setting}"), problem));
        if self.evaluations == 0 {
            return bad("evaluations", "must be at least 1".into());
        }
        if !(self.sigma > 0.0 && self.sigma <= 1.0) {
            return bad(
                "sigma",
                format!(
                    "must be in (0, 1] (a fraction of the box width), got {}",
                    self.sigma
                ),
            );
        }
        if let Some(p) = self.population {
            if p < 2 {
                return bad("population", format!("must be at least 2, got {p}"));
            }
        }
        if !(self.tol_x >= 0.0 && self.tol_x.is_finite()) {
            return bad(
                "tol_x",
                format!("must be non-negative and finite, got {}", self.tol_x),
            );
        }
        if !(self.tol_fun >= 0.0 && self.tol_fun.is_finite()) {
            return bad(
                "tol_fun",
                format!("must be non-negative and finite, got {}", self.tol_fun),
            );
        }
        Ok(())
    }
}

impl RefineSpec {
    /// Check the refinement settings, naming the field (`refine.sigma`).
    ///
    /// # Errors
    /// [`TaskError::Invalid`] naming the first offending field.
    pub fn validate(&self) -> Result<(), TaskError> {
        match self {
            RefineSpec::Off => Ok(()),
            RefineSpec::On(s) => s.validate(),
        }
    }

    /// Evaluations each refinement run may spend (for the work estimate); 0 when off.
    pub fn budget(&self) -> f64 {
        match self {
            RefineSpec::Off => 0.0,
            RefineSpec::On(s) => s.evaluations as f64,
        }
    }

    /// Whether the refinement runs.
    pub fn is_on(&self) -> bool {
        matches!(self, RefineSpec::On(_))
    }
}
