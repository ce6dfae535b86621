//! A plan's `summary.json` as the input of a re-timing (its decision vector, `t_f` and row
//! spacing), and the `summary.json` a re-timing writes. Shared by `stewart retime` and the
//! Python package's `stewart.retime`, so that both read and write exactly the same.

use serde::Serialize;

use crate::base::plan_dir::TrajectoryDigest;
use crate::check::dense::DenseCheck;
use crate::model::problem::Problem;
use crate::retime::report::TimingReport;
use crate::retime::types::DEFAULT_RETIME_MARGIN;
use crate::retime::types::RetimeOptions;
use crate::retime::types::Retimed;
use task::TimeSpec;

/// A field of a plan summary that is missing, malformed or does not match the task.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("summary.json `{field}`: {problem}")]
pub struct PlanSummaryError {
    /// The field (`t_f`, `control_points`, `control_points[3]`).
    pub field: String,
    /// What is wrong with it.
    pub problem: String,
}

fn bad(field: impl Into<String>, problem: impl Into<String>) -> PlanSummaryError {
    PlanSummaryError {
        field: field.into(),
        problem: problem.into(),
    }
}

/// What a re-timing reads from a plan's `summary.json`.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanSummary {
    /// The decision vector: the free control points (the problem's dimension each), then
    /// `t_f` if the task's time is free.
    pub decision: Vec<f64>,
    /// All `n + 3` control points `[px, py, pz, ψ, θ, φ]`, as the summary holds them.
    pub control_points: Vec<Vec<f64>>,
    /// The plan's travel time, s.
    pub t_f: f64,
    /// Uniform instants of the plan's `trajectory.csv` rows: the summary's
    /// `output_samples`; for a summary written before that key, `check.samples` (such
    /// plans wrote one row per check sample); the task's `resolution.output_samples` if
    /// the summary has neither.
    pub samples: u64,
}

impl PlanSummary {
    /// Read a plan's summary for `problem`'s task, checking that its control points are
    /// the task's (count, six finite numbers each, the fixed ends equal to the task's start
    /// and goal) and that `t_f` is a positive number.
    ///
    /// # Errors
    /// [`PlanSummaryError`] naming the field.
    pub fn from_json(
        problem: &Problem,
        summary: &serde_json::Value,
    ) -> Result<Self, PlanSummaryError> {
        let cps: Vec<Vec<f64>> = serde_json::from_value(
            summary
                .get("control_points")
                .cloned()
                .ok_or_else(|| bad("control_points", "missing"))?,
        )
        .map_err(|_| {
            bad(
                "control_points",
                "expected an array of [px, py, pz, psi, theta, phi]",
            )
        })?;
        let t_f = summary
            .get("t_f")
            .ok_or_else(|| bad("t_f", "missing"))?
            .as_f64()
            .ok_or_else(|| bad("t_f", "expected a number"))?;
        if !(t_f > 0.0 && t_f.is_finite()) {
            return Err(bad(
                "t_f",
                format!("must be positive and finite, got {t_f}"),
            ));
        }
        let task = problem.task();
        if cps.len() != task.control_points {
            return Err(bad(
                "control_points",
                format!(
                    "has {} points, the task says {}",
                    cps.len(),
                    task.control_points
                ),
            ));
        }
        for (k, p) in cps.iter().enumerate() {
            if !(p.len() == 6 && p.iter().all(|v| v.is_finite())) {
                return Err(bad(
                    format!("control_points[{k}]"),
                    "expected 6 finite numbers",
                ));
            }
        }
        let n = cps.len();
        for (name, pose, range) in [("start", &task.start, 0..3), ("goal", &task.goal, n - 3..n)] {
            for k in range {
                let d = (0..6)
                    .map(|c| (cps[k][c] - pose[c]).abs())
                    .fold(0.0, f64::max);
                // The plan wrote these from the same task: equal up to rounding.
                if d > 1e-9 {
                    return Err(bad(
                        format!("control_points[{k}]"),
                        format!(
                            "is not the task's {name} (off by {d:.3e}): the plan was made for a \
                             different task"
                        ),
                    ));
                }
            }
        }
        let dim = problem.dim();
        let mut decision: Vec<f64> = cps[3..n - 3]
            .iter()
            .flat_map(|p| p[..dim].to_vec())
            .collect();
        if matches!(task.time, TimeSpec::Free { .. }) {
            decision.push(t_f);
        }
        if decision.len() != problem.bounds().dim() {
            return Err(bad(
                "control_points",
                "does not match the task's decision vector",
            ));
        }
        let samples = match (
            summary.get("output_samples"),
            summary.pointer("/check/samples"),
        ) {
            (Some(v), _) => v
                .as_u64()
                .ok_or_else(|| bad("output_samples", "expected a non-negative integer"))?,
            (None, Some(v)) => v
                .as_u64()
                .ok_or_else(|| bad("check.samples", "expected a non-negative integer"))?,
            (None, None) => task.resolution.output_samples as u64,
        };
        Ok(Self {
            decision,
            control_points: cps,
            t_f,
            samples,
        })
    }

    /// The plan's written row spacing as a rate, Hz: `(samples − 1) / t_f` (the default
    /// output rate of a re-timing).
    pub fn rate_hz(&self) -> f64 {
        (self.samples.max(2) - 1) as f64 / self.t_f
    }

    /// The options of `stewart retime`: `grid` intervals, `rate_hz` (default
    /// [`Self::rate_hz`]), the default margin, no slow-down, the smooth window if any.
    pub fn options(&self, grid: usize, rate_hz: Option<f64>, smooth: Option<f64>) -> RetimeOptions {
        RetimeOptions {
            grid,
            rate_hz: rate_hz.unwrap_or_else(|| self.rate_hz()),
            margin: DEFAULT_RETIME_MARGIN,
            slowdown: 1.0,
            smooth,
            jerk: None,
        }
    }
}

/// `summary.json` of a re-timing (`stewart retime`, `stewart.retime`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RetimeSummary {
    /// Crate version that made it.
    pub version: String,
    /// The plan directory it re-timed (`null` for an in-memory plan of the Python
    /// package).
    pub source_plan: Option<String>,
    /// Whether the dense check found the re-timed trajectory within every limit.
    pub feasible: bool,
    /// What the dense check found violated.
    pub violations: Vec<String>,
    /// Travel time of the new timing, s.
    pub t_f: f64,
    /// The re-timing's report.
    pub timing: TimingReport,
    /// The record of the re-timing's `trajectory.csv` (see [`TrajectoryDigest`]).
    pub trajectory: TrajectoryDigest,
    /// The dense check of the re-timed rows.
    pub check: DenseCheck,
    /// The plan's control points (the path is unchanged).
    pub control_points: Vec<Vec<f64>>,
}

impl RetimeSummary {
    /// The summary of `retimed`, made with `options` from `plan`.
    pub fn new(
        source_plan: Option<String>,
        plan: &PlanSummary,
        options: &RetimeOptions,
        retimed: &Retimed,
    ) -> Self {
        let timing = retimed.report(options, plan.t_f);
        Self {
            version: env!("CARGO_PKG_VERSION").into(),
            source_plan,
            feasible: retimed.check.feasible,
            violations: retimed.check.violations.clone(),
            t_f: timing.t_f_after,
            timing,
            trajectory: TrajectoryDigest::of_rows(&retimed.rows),
            check: retimed.check.clone(),
            control_points: plan.control_points.clone(),
        }
    }
}
