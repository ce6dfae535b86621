//! What the figures share: the plans, the reproduction's budget and robot, loading a
//! shipped task with them, and a finished [`Run`].
//!
//! **Architecture Invariant:** this module imports no other module of `figures`; the
//! parent and every figure module import from it.

use std::path::Path;

use anyhow::{Context, Result};
use dynamics::Robot;
use planner::trajectory::EvaluatedRow;
use planner::{Plan, Problem, Summary, Task};

/// Task files, workspace-relative.
pub(super) const TASK_DIR: &str = "data/tasks";
/// The chapter's swarm: 40 particles, at most 350 iterations.
pub(super) const CHAPTER_PARTICLES: usize = 40;
/// See [`CHAPTER_PARTICLES`].
pub(super) const CHAPTER_ITERATIONS: usize = 350;
/// Refinement evaluations per basin of the reproduction: the planner's default when
/// docs/reproduction.md was measured (it is 3000 since; `planner::DEFAULT_REFINE_EVALUATIONS`).
pub(super) const REPRODUCTION_REFINE_EVALUATIONS: u64 = 2000;
/// The robot every figure is planned on, workspace-relative: the chapter's model (no leg
/// spin, Eq. 7; no joint limits or leg radii), not the shipped tasks' exact machine
/// `data/robots/chapter.json`, so that the figures compare like with like.
pub(super) const REPRODUCTION_ROBOT: &str = "data/robots/chapter-no-spin.json";
/// Swarm size with `--quick`.
pub(super) const QUICK_PARTICLES: usize = 12;
/// Iterations with `--quick`.
pub(super) const QUICK_ITERATIONS: usize = 20;
/// Samples per path in the figures and their CSVs (the feasibility check in
/// `summary.csv` is the planner's own, on `resolution.check_samples` samples).
pub(super) const PLOT_SAMPLES: usize = 201;
/// Samples of the straight path of Fig. 3 (its CSV and zero crossings).
pub(super) const FIG3_SAMPLES: usize = 1001;
/// Every how many of them Fig. 3 draws (keeps the SVG small).
pub(super) const FIG3_PLOT_STRIDE: usize = 4;

/// The plans: task file stem and legend label.
pub(super) const PLANS: [(&str, &str); 7] = [
    ("force-constant", "constant orientation"),
    ("force-varied", "varied orientation"),
    ("energy", "μ = 0 (energy)"),
    ("mixed-0.3", "μ = 0.3"),
    ("mixed-0.6", "μ = 0.6"),
    ("mixed-0.8", "μ = 0.8"),
    ("time", "μ = 1 (time)"),
];

/// A finished plan and its densely sampled path for the figures.
pub(super) struct Run {
    pub(super) name: &'static str,
    pub(super) label: &'static str,
    pub(super) problem: Problem,
    pub(super) plan: Plan,
    pub(super) summary: Summary,
    /// [`PLOT_SAMPLES`] samples with inverse dynamics (singular samples left out).
    pub(super) rows: Vec<EvaluatedRow>,
}

/// Load a shipped task, optionally with the quick budget or another seed.
pub(super) fn load(root: &Path, name: &str, quick: bool, seed: Option<u64>) -> Result<Problem> {
    let path = root.join(TASK_DIR).join(format!("{name}.json"));
    let mut task =
        Task::from_file(&path).with_context(|| format!("task file {}", path.display()))?;
    // The reproduction's numbers were measured before a task could keep the swarm's
    // archive (`optimizer.archive`, which `force-varied` sets): refine from the final
    // personal bests, as then.
    task.optimizer.archive = None;
    // ... and without the polish after the constraint-point rounds (`search.polish`,
    // which `force-varied` sets too).
    task.search.polish = 0;
    // ... and with one swarm (`search.starts`, which `force-varied-step` sets) and the
    // default number of refined basins (`search.basins`, which `force-varied` sets).
    task.search.starts = 1;
    task.search.basins = planner::DEFAULT_BASINS;
    // A task may set its own swarm shape at about the same budget (`"optimizer":
    // {"particles": 160, "max_iterations": 87}`): the reproduction still runs the
    // chapter's.
    let default_but_shape = {
        let mut o = task.optimizer.clone();
        o.particles = planner::DEFAULT_PARTICLES;
        o.max_iterations = planner::DEFAULT_ITERATIONS;
        o == planner::default_optimizer()
    };
    if quick {
        task.optimizer.particles = QUICK_PARTICLES;
        task.optimizer.max_iterations = QUICK_ITERATIONS;
    } else if default_but_shape {
        // The reproduction runs the chapter's budget, 40 particles × 350 iterations; the
        // planner's default spends about the same evaluations as 80 × 174
        // (docs/log/planner.md, "Measuring plan quality"). All 350 iterations, as the
        // chapter's figures: the default stagnation stop is off here.
        task.optimizer.particles = CHAPTER_PARTICLES;
        task.optimizer.max_iterations = CHAPTER_ITERATIONS;
        task.optimizer.stall = None;
    }
    if let Some(seed) = seed {
        task.seed = seed;
    }
    // The reproduction's numbers (docs/reproduction.md) were measured without the
    // subdivided refinement that some shipped tasks now set: keep them comparable.
    task.resolution.refine_subdivision = 1;
    // ... and with the refinement's default budget of then, 2000 evaluations per basin
    // (also where a task file sets its own, as `force-varied` does).
    if let planner::RefineSpec::On(r) = &mut task.refine {
        r.evaluations = REPRODUCTION_REFINE_EVALUATIONS;
    }
    // ... and with the time plan's `t_f` a searched coordinate (`search.closed_form_time`
    // came later).
    task.search.closed_form_time = false;
    task.robot = root.join(REPRODUCTION_ROBOT);
    let robot = Robot::from_file(&task.robot)
        .with_context(|| format!("robot file {} of {name}", task.robot.display()))?;
    Problem::new(task, robot).with_context(|| format!("task file {}", path.display()))
}
