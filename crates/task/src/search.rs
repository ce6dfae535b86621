//! The task file's `search` key: the search box of the free control points and the
//! search's effort beyond the swarm and the refinement (multi-start, basins, polish,
//! continuation, the closed-form travel time). Every key has a default; the shipped
//! tasks that set one say why in docs/decisions.md.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::error::{TaskError, invalid};
use crate::fields::{is_one_usize, is_true, is_zero, is_zero_usize};
use crate::timing::TimingSpec;

/// Search box of the free control points.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct SearchSpec {
    /// How the box is made: from the reachable workspace or by widening the box spanned
    /// by start and goal by the margins below. Absent: see [`SearchSpec::resolved`].
    #[serde(rename = "box", skip_serializing_if = "Option::is_none")]
    pub kind: Option<SearchBox>,
    /// Widening of the position box on each side, m (`"box": "margin"` only).
    pub position_margin: f64,
    /// Widening of the angle box on each side, rad (varied orientation, `"box":
    /// "margin"` only).
    pub angle_margin: f64,
    /// Evaluations of a CMA-ES polish after the constraint-point rounds, when they ended
    /// feasible (on the problem with the points priced, the refinement's settings
    /// otherwise). Its point is kept if it passes the dense check; if it breaks a limit
    /// between the nodes, it is polished again with its violating instants priced (up to
    /// `polish_passes` runs), and if no pass passes, the rounds run again from the last
    /// point and their result is kept when feasible and cheaper. 0 (default) = off;
    /// `force-varied` sets 12000. See docs/log/planner.md, "Polish after the rounds", "The
    /// polish through the rounds" and "Polish passes".
    #[serde(skip_serializing_if = "is_zero")]
    pub polish: u64,
    /// Runs of the polish, each of `polish` evaluations, at most: a run whose point breaks
    /// a limit between the nodes is followed by one from that point with its violating
    /// instants added to the constraint points. 1 = the polish once, then the rounds.
    /// Default [`DEFAULT_POLISH_PASSES`]; only used when `polish` > 0.
    #[serde(skip_serializing_if = "is_default_polish_passes")]
    pub polish_passes: usize,
    /// Extra swarms of the global stage, run only on evaluations the swarm saved by
    /// stopping early on the stagnation rule (never beyond `particles × (1 +
    /// max_iterations)` in all), each from its own seed stream; the best swarm's point is
    /// refined. 0 (default) = off, the plan of a single swarm. See docs/log/planner.md,
    /// "Multi-start".
    #[serde(skip_serializing_if = "is_zero_usize")]
    pub restarts: usize,
    /// Distinct optima of the swarm refined at the end of the global stage: the swarm's
    /// best and the next-best particles' personal bests that lie apart from every one
    /// chosen before (see `basins.rs`), each refined by the CMA-ES, the best refined one
    /// kept. 1 = the swarm's best only. Default [`DEFAULT_BASINS`]; see docs/log/planner.md,
    /// "Multi-basin refinement".
    #[serde(skip_serializing_if = "is_default_basins")]
    pub basins: usize,
    /// Further initial steps of the refinement, each a fraction of every box width as
    /// `refine.sigma`: every basin is refined again from its start with each step in place
    /// of `refine.sigma`, on the refinement's full budget each, and the lowest refined
    /// point of all the runs is kept (the dense-check acceptance over them all). A wider
    /// step lets a run leave the class of paths its start lies in, a small one polishes
    /// within it. Empty (default) = `refine.sigma` alone; at most [`MAX_EXTRA_SIGMAS`],
    /// each in (0, 1]; needs the refinement on. `time-optimal` sets `[0.1]`; see
    /// docs/log/planner.md, "A second refinement step".
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub extra_sigmas: Vec<f64>,
    /// A continuation of the refinement from a relaxed force limit: every basin and step
    /// refined on the task with `limits.f_max` multiplied by `f_max_factor`, then the
    /// `runs` lowest of those points refined again on the task itself (`sigma`,
    /// `evaluations`), and the lowest point of all that passes the dense check kept;
    /// with `swarm_f_max_factor` the swarms price a relaxed `f_max` too. Absent
    /// (default) = off; needs the refinement on. `time-optimal` sets it; see
    /// docs/log/planner.md, "Continuation from a relaxed force limit" and "Relaxed swarms".
    #[serde(skip_serializing_if = "Option::is_none")]
    pub continuation: Option<ContinuationSpec>,
    /// Independent swarms of the global stage, each with the full budget (`particles ×
    /// (1 + max_iterations)`) from its own seed stream, run one after the other; the
    /// best swarm's point is refined, and every swarm's best is a candidate start of the
    /// multi-basin refinement. 1 (default) = one swarm. For tasks whose seeds end in
    /// different classes of paths whatever the budget (`force-varied-step` sets 40 swarms of 80 × 87, `time-optimal` 64 of 40 × 22); see
    /// docs/log/planner.md, "Independent swarms".
    #[serde(skip_serializing_if = "is_one_usize")]
    pub starts: usize,
    /// Under the time cost, the uniform clock and a free time, the travel time of every
    /// candidate path is the shortest its shape allows within the limits that depend on
    /// it (leg rate, acceleration and force, which are intervals of `1/t_f²` in closed
    /// form; with actuator data also the RMS rating and the force envelope), instead of a
    /// searched coordinate: a decision's `t_f` below that is raised to it. Default
    /// `true`. See docs/log/planner.md, "Travel time in closed form".
    #[serde(skip_serializing_if = "is_true")]
    pub closed_form_time: bool,
}

/// Default `search.basins`: 4. Measured against 1 and 2 on ten tasks, seeds 1–10
/// (docs/log/planner.md, "Multi-basin refinement"): no median rose, `time`'s fell from 0.73 %
/// to 0.23 % above the reference and `mixed-0.6`'s from 0.40 % to 0.19 %; 2 basins gave
/// `force-varied`'s gain but only part of the others'.
pub const DEFAULT_BASINS: usize = 4;
/// Default `search.polish_passes`. Measured on `force-varied`, seeds 1–10 (docs/log/planner.md,
/// "Polish passes"): the median 0.40 % above the reference with 1 pass, 0.07 % with 4.
pub const DEFAULT_POLISH_PASSES: usize = 4;
/// Largest accepted `search.polish_passes` (each is a polish of its own).
pub const MAX_POLISH_PASSES: usize = 64;
/// Largest accepted `search.basins` (each is a refinement run of its own).
pub const MAX_BASINS: usize = 64;
/// Largest accepted length of `search.extra_sigmas` (each multiplies the refinement's
/// runs).
pub const MAX_EXTRA_SIGMAS: usize = 8;
/// Largest accepted `search.starts` (each is a swarm with the full budget).
pub const MAX_STARTS: usize = 64;

fn is_default_polish_passes(v: &usize) -> bool {
    *v == DEFAULT_POLISH_PASSES
}

fn is_default_basins(v: &usize) -> bool {
    *v == DEFAULT_BASINS
}

impl Default for SearchSpec {
    fn default() -> Self {
        SearchSpec {
            kind: None,
            position_margin: 0.6,
            angle_margin: 0.5,
            polish: 0,
            polish_passes: DEFAULT_POLISH_PASSES,
            restarts: 0,
            basins: DEFAULT_BASINS,
            extra_sigmas: Vec::new(),
            continuation: None,
            starts: 1,
            closed_form_time: true,
        }
    }
}

impl SearchSpec {
    /// The box in use: `search.box` if given; otherwise `"workspace"`, except under
    /// `"timing": "time-optimal"`, where the workspace box was measured to leave one seed
    /// of ten (seed 9 of `time-optimal.json`) with a final timing above the actuators' RMS
    /// rating, which the constraint-point rounds cannot repair (an integral, not a limit
    /// at an instant), while the margin box planned all ten feasible (docs/log/planner.md),
    /// so the default stays `"margin"` there (but for `dominate_uniform`, whose plan starts
    /// from the uniform-clock plan and so searches its box).
    pub fn resolved(&self, timing: &TimingSpec) -> SearchBox {
        match (self.kind, timing) {
            (Some(k), _) => k,
            // `dominate_uniform` searches the box of the uniform-clock plan it must beat.
            (None, TimingSpec::TimeOptimal(o)) if o.dominate_uniform => SearchBox::Workspace,
            (None, TimingSpec::TimeOptimal(_)) => SearchBox::Margin,
            (None, TimingSpec::Uniform) => SearchBox::Workspace,
        }
    }
}

/// `search.box`: where the box of the free control points comes from.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum SearchBox {
    /// The bounding box of the positions (and angles) where every leg length is within
    /// `[l_min, l_max]` at the start and goal orientations (see `workspace.rs`).
    #[default]
    Workspace,
    /// The box spanned by start and goal, widened by `position_margin` / `angle_margin`
    /// (the behaviour before `search.box` existed).
    Margin,
}

/// Largest accepted `search.continuation.f_max_factor`.
pub const MAX_F_MAX_FACTOR: f64 = 10.0;

/// Default `search.continuation.runs`.
pub const DEFAULT_CONTINUATION_RUNS: usize = 4;

/// Default `search.continuation.sigma`.
pub const DEFAULT_CONTINUATION_SIGMA: f64 = 0.01;

/// `search.continuation` (absent = off).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ContinuationSpec {
    /// Factor on `limits.f_max` of the first stage: every basin and step is refined on
    /// the task with `f_max · f_max_factor` (a drive's envelope and rating are not
    /// relaxed). In `(1, MAX_F_MAX_FACTOR]`.
    pub f_max_factor: f64,
    /// The lowest relaxed points (by their relaxed pseudo-cost; ties: the earlier run)
    /// refined again on the task itself. In `1..=MAX_BASINS`; default
    /// [`DEFAULT_CONTINUATION_RUNS`].
    #[serde(default = "default_runs")]
    pub runs: usize,
    /// Evaluations of each second run; absent = `refine.evaluations`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub evaluations: Option<u64>,
    /// Initial step of each second run, a fraction of every box width; in `(0, 1]`;
    /// default [`DEFAULT_CONTINUATION_SIGMA`].
    #[serde(default = "default_sigma")]
    pub sigma: f64,
    /// Factor on `limits.f_max` for the swarms of the global stage (every swarm:
    /// `search.starts`, `search.restarts`), whose bests are the basins; absent = the
    /// swarms price the task itself. In `(1, MAX_F_MAX_FACTOR]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub swarm_f_max_factor: Option<f64>,
}

fn default_runs() -> usize {
    DEFAULT_CONTINUATION_RUNS
}

fn default_sigma() -> f64 {
    DEFAULT_CONTINUATION_SIGMA
}

impl ContinuationSpec {
    /// Check the fields, naming the first bad one; `refine_on`: whether the refinement
    /// it belongs to runs.
    ///
    /// # Errors
    /// [`TaskError::Invalid`] naming `search.continuation.<field>` (or
    /// `search.continuation` when the refinement is off).
    pub fn validate(&self, refine_on: bool) -> Result<(), TaskError> {
        let field = |f: &str| format!("search.continuation.{f}");
        let factors = std::iter::once(("f_max_factor", self.f_max_factor))
            .chain(self.swarm_f_max_factor.map(|k| ("swarm_f_max_factor", k)));
        for (name, k) in factors {
            if !(k > 1.0 && k <= MAX_F_MAX_FACTOR) {
                return Err(invalid(
                    &field(name),
                    format!(
                        "must be in (1, {MAX_F_MAX_FACTOR}] (a factor on limits.f_max), got {k}"
                    ),
                ));
            }
        }
        if !(1..=MAX_BASINS).contains(&self.runs) {
            return Err(invalid(
                &field("runs"),
                format!(
                    "must be in 1..={} (each is a refinement run of its own), got {}",
                    MAX_BASINS, self.runs
                ),
            ));
        }
        if self.evaluations == Some(0) {
            return Err(invalid(&field("evaluations"), "must be at least 1, got 0"));
        }
        if !(self.sigma > 0.0 && self.sigma <= 1.0) {
            return Err(invalid(
                &field("sigma"),
                format!(
                    "must be in (0, 1] (a fraction of each box width), got {}",
                    self.sigma
                ),
            ));
        }
        if !refine_on {
            return Err(invalid(
                "search.continuation",
                "a stage of the refinement, which is off (\"refine\": false)",
            ));
        }
        Ok(())
    }

    /// Evaluations of the second stage (for the work estimate), given the refinement's
    /// own per run.
    pub fn budget(&self, refine_evaluations: u64) -> f64 {
        (self.runs as f64) * self.evaluations.unwrap_or(refine_evaluations) as f64
    }
}

/// Particles of the constraint-point rounds' re-optimisation swarm. Not a task key: the
/// rounds' fixed size, which the work estimate ([`crate::SizeEstimate`]) counts.
pub const REOPT_PARTICLES: usize = 20;
/// Iterations of the re-optimisation swarm (20 × 61 ≈ 1,200 evaluations per round,
/// under a tenth of the default global stage's 14,000).
pub const REOPT_ITERATIONS: usize = 60;
