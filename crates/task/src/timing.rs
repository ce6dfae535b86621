//! The task file's `timing` key: the uniform clock (`t = s·t_f`, the chapter's) or the
//! time-optimal timing of each candidate path, with its options
//! ([`TimeOptimalOptions`]). The checks that need the rest of the task (which costs the
//! option serves) are in [`Task::validate`](crate::Task::validate).

use std::borrow::Cow;

use schemars::{JsonSchema, Schema, SchemaGenerator, json_schema};
use serde::{Deserialize, Serialize};

use crate::fields::is_false;

/// Largest accepted leg jerk limit (`timing.time-optimal.jerk`, `stewart retime --jerk`),
/// m/s³: far above any actuator's; keeps the jerk-limited solve's scaling sane.
pub const MAX_JERK: f64 = 1e6;

/// Default `mixed_levels`: 600 levels of `ṡ²`, so that one step between neighbours at
/// the default grid is an `s̈` of about 2.5 % of the largest the time-optimal timing
/// reaches on the chapter's paths (the uniform clock's own level is always added).
pub const DEFAULT_MIXED_LEVELS: usize = 600;
/// Default `mixed_grid`: 200 intervals.
pub const DEFAULT_MIXED_GRID: usize = 200;

/// How the path is timed.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub enum TimingSpec {
    /// `t = s·t_f` (the chapter's).
    #[default]
    Uniform,
    /// The time-optimal timing of every candidate path.
    TimeOptimal(TimeOptimalOptions),
}

/// Options of `{"time-optimal": {...}}`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct TimeOptimalOptions {
    /// Grid intervals for each candidate inside the swarm.
    pub grid: usize,
    /// Grid intervals for the final plan.
    pub final_grid: usize,
    /// The smooth option for the final plan (window in `s`, in `(0, 0.5]`: `ṡ²` averaged
    /// over it, then slowed just enough to keep the limits); the swarm scores the
    /// bang-bang optimum.
    pub smooth: Option<f64>,
    /// The jerk-limited timing for the final plan: the leg jerk limit, m/s³, in
    /// `(0, MAX_JERK]`; the swarm scores the bang-bang optimum. Not written when absent,
    /// so task echoes stay as they were.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub jerk: Option<f64>,
    /// Mixed cost: levels of `ṡ` of the final plan's mixed-cost-optimal timing (a
    /// dynamic programme); 0 = not used.
    pub mixed_levels: usize,
    /// Mixed cost: grid intervals of that dynamic programme.
    pub mixed_grid: usize,
    /// Time cost: how the swarm prices a candidate path whose time-optimal timing breaks
    /// the actuators' RMS rating.
    pub swarm_rms: SwarmRms,
    /// Levels of `ṡ²` per grid point of the final re-timing's RMS dynamic programme;
    /// 0 = its default rule.
    pub rms_levels: usize,
    /// Mixed cost: plan the uniform-clock plan first and return a plan no worse than it in
    /// both travel time and energy. Not written when off.
    #[serde(skip_serializing_if = "is_false")]
    pub dominate_uniform: bool,
}

/// How the swarm prices the RMS (thermal) rating under the time cost.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum SwarmRms {
    /// The pure time-optimal `T*`, with the RMS excess of that timing as a penalty.
    #[default]
    Penalty,
    /// The fastest member of the force-capped family that meets the rating: the path's
    /// RMS-limited time within that family.
    ForceCap,
}

impl<'de> Deserialize<'de> for SwarmRms {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error as _;
        match String::deserialize(d)?.as_str() {
            "penalty" => Ok(SwarmRms::Penalty),
            "force-cap" => Ok(SwarmRms::ForceCap),
            other => Err(D::Error::custom(format!(
                "swarm_rms: expected \"penalty\" or \"force-cap\", got \"{other}\""
            ))),
        }
    }
}

impl Default for TimeOptimalOptions {
    fn default() -> Self {
        TimeOptimalOptions {
            grid: 150,
            final_grid: 1000,
            smooth: None,
            jerk: None,
            mixed_levels: DEFAULT_MIXED_LEVELS,
            mixed_grid: DEFAULT_MIXED_GRID,
            swarm_rms: SwarmRms::default(),
            rms_levels: 0,
            dominate_uniform: false,
        }
    }
}

/// `"uniform"`, `"time-optimal"` or `{"time-optimal": {..}}`, as [`TimingSpec`]'s
/// `Deserialize` reads.
impl JsonSchema for TimingSpec {
    fn schema_name() -> Cow<'static, str> {
        "TimingSpec".into()
    }

    fn json_schema(generator: &mut SchemaGenerator) -> Schema {
        json_schema!({
            "description": "`\"uniform\"` (t = s·t_f), `\"time-optimal\"` (its default options) or `{\"time-optimal\": {..}}`.",
            "oneOf": [
                { "type": "string", "enum": ["uniform", "time-optimal"] },
                {
                    "type": "object",
                    "properties": { "time-optimal": generator.subschema_for::<TimeOptimalOptions>() },
                    "required": ["time-optimal"],
                    "additionalProperties": false,
                },
            ],
        })
    }
}

impl Serialize for TimingSpec {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        match self {
            TimingSpec::Uniform => s.serialize_str("uniform"),
            TimingSpec::TimeOptimal(o) => {
                let mut m = s.serialize_map(Some(1))?;
                m.serialize_entry("time-optimal", o)?;
                m.end()
            }
        }
    }
}

impl<'de> Deserialize<'de> for TimingSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error as _;
        let v = serde_json::Value::deserialize(d)?;
        let expected = "expected \"uniform\", \"time-optimal\" or {\"time-optimal\": {\"grid\": .., \"final_grid\": ..}}";
        match &v {
            serde_json::Value::String(s) if s == "uniform" => Ok(TimingSpec::Uniform),
            serde_json::Value::String(s) if s == "time-optimal" => {
                Ok(TimingSpec::TimeOptimal(TimeOptimalOptions::default()))
            }
            serde_json::Value::Object(m) if m.len() == 1 && m.contains_key("time-optimal") => {
                let o = serde_json::from_value(m["time-optimal"].clone())
                    .map_err(|e| D::Error::custom(format!("timing.time-optimal: {e}")))?;
                Ok(TimingSpec::TimeOptimal(o))
            }
            other => Err(D::Error::custom(format!("timing: {expected}, got {other}"))),
        }
    }
}
