//! Adaptive constraint-point rounds (`resolution.constraint_rounds`), the stage after the
//! optimiser: dense-check the incumbent; if it breaks a limit between the nodes, add the
//! instants of the worst violations as constraint points (see `model/problem/points.rs`),
//! re-optimise locally from the incumbent with those points priced, and repeat until the
//! dense check is clean or the rounds are spent.
//!
//! The re-optimisation is one function, [`reoptimise`], so that another local stage can
//! replace it: today a short particle swarm in a box around the incumbent, seeded with
//! the incumbent (so it never returns a worse pseudo-cost under the augmented problem).
//!
//! The constraint points are path parameters `s`; under the uniform clock they are the
//! fractions `t/t_f`. Under `"timing": "time-optimal"` the rounds work from the dense
//! check of the final timing (its rows' times mapped back to `s`), and the points are
//! priced by `model/problem/timed.rs`: lengths, `det`, joints and interference at the points as here,
//! the timing's limits by adding the points to each candidate's timing grid.

use serde::Serialize;

use crate::base::search_settings;
use crate::base::trajectory::EvaluatedRow;
use crate::check::dense::DenseCheck;
use crate::check::instants;
use crate::model::problem::Problem;
use crate::model::problem::points;
use crate::model::problem::points::PointLimits;
use crate::retime::final_plan;
use crate::retime::final_plan::Clock;
use task::{REOPT_ITERATIONS, REOPT_PARTICLES};

/// Half-width of the re-optimisation box around the incumbent, as a fraction of each
/// coordinate's full range: local enough that the swarm refines rather than restarts,
/// wide enough to move a peak by the few percent a between-node violation needs.
pub const LOCAL_BOX_FRACTION: f64 = 0.05;
/// Largest margin at the constraint points that the doubling per round reaches (the old
/// blanket node margin, 5 %).
pub(crate) const MAX_POINT_MARGIN: f64 = 0.05;
/// `constraint_rounds` of `summary.json`: what the rounds did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RoundsReport {
    /// Rounds that re-optimised (0 when the optimiser's best was already clean).
    pub rounds: usize,
    /// The rounds allowed (`resolution.constraint_rounds`).
    pub max_rounds: usize,
    /// The constraint points in use at the end, as path parameters `s` (under the uniform
    /// clock the fractions `t/t_f` of the travel time).
    pub points: Vec<f64>,
    /// Whether the dense check was clean before the first round and after each round.
    pub feasible_after: Vec<bool>,
    /// Objective evaluations spent by the re-optimisations.
    pub evaluations: u64,
    /// Why the rounds did not run, if they did not.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub skipped: Option<String>,
    /// Whether the rounds ended infeasible and a second global stage (swarm and
    /// refinement with the constraint points priced, then rounds again) was run; its
    /// result is kept only when it passes the dense check. Absent when not needed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub global_restart: Option<GlobalRestart>,
    /// Whether the rounds (and the restart) ended infeasible and the rounds were run
    /// again from the multi-basin refinement's other candidates (`search.basins` > 1;
    /// plan/pipeline.rs `basin_fallback`); when one ended feasible, the fields above add its
    /// rounds to the first ones. Absent when not needed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub basin_fallback: Option<BasinFallback>,
    /// Whether the rounds were also run from a cheaper refined basin that the
    /// refinement's acceptance rule had dropped for failing the dense check (plan/pipeline.rs
    /// `cheaper_basin`); when kept, the fields above add its rounds to the first ones.
    /// Absent when not needed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cheaper_basin: Option<CheaperBasin>,
    /// Whether the polish (`search.polish`) found a point that failed the dense check and
    /// the rounds were run again from it (plan/pipeline.rs `polish_stage`); when kept, the fields
    /// above add those rounds to the earlier ones. Absent when not needed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub polish_rounds: Option<CheaperBasin>,
    /// What the polish's passes did (absent when it did not run or did not move the
    /// rounds' point).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub polish: Option<PolishReport>,
}

/// The polish of [`RoundsReport::polish`] (plan/pipeline.rs `polish_stage`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PolishReport {
    /// CMA-ES runs (at most `search.polish_passes`): the first from the rounds' point,
    /// each next one from the last one's point, whose violating instants were added to
    /// the constraint points.
    pub passes: usize,
    /// Constraint points the passes added.
    pub points_added: usize,
    /// Whether the last pass's point passed the dense check, was cheaper than the rounds'
    /// point and became the plan.
    pub kept: bool,
    /// Objective evaluations of all passes.
    pub evaluations: u64,
}

/// The extra rounds of [`RoundsReport::cheaper_basin`] (from a cheaper refined basin) and
/// of [`RoundsReport::polish_rounds`] (from the polished point).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CheaperBasin {
    /// Whether its rounds ended feasible at a lower pseudo-cost (and it became the plan).
    pub kept: bool,
    /// Objective evaluations its rounds spent.
    pub evaluations: u64,
}

/// The fallback of [`RoundsReport::basin_fallback`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BasinFallback {
    /// Candidates whose rounds were run, cheapest first (the last one's result is the
    /// plan when `feasible`).
    pub tried: usize,
    /// Whether one's rounds ended feasible (and it became the plan).
    pub feasible: bool,
    /// Objective evaluations the fallback's rounds spent.
    pub evaluations: u64,
}

impl RoundsReport {
    /// The report before any round: nothing run, added or checked, `max_rounds` allowed.
    pub(crate) fn none_yet(max_rounds: usize) -> Self {
        RoundsReport {
            rounds: 0,
            max_rounds,
            points: Vec::new(),
            feasible_after: Vec::new(),
            evaluations: 0,
            skipped: None,
            global_restart: None,
            basin_fallback: None,
            cheaper_basin: None,
            polish_rounds: None,
            polish: None,
        }
    }

    /// This report of rounds that ran after the `earlier` ones (a global restart, a
    /// basin's rounds, the polish's): their rounds and evaluations added, their
    /// `feasible_after` first, and the records of the repairs that led here
    /// (`global_restart`, `basin_fallback`, `cheaper_basin`, `polish_rounds`) kept where
    /// this report has none of its own.
    pub(crate) fn after(&mut self, earlier: &RoundsReport) {
        self.rounds += earlier.rounds;
        self.evaluations += earlier.evaluations;
        let mut fa = earlier.feasible_after.clone();
        fa.extend(self.feasible_after.iter().copied());
        self.feasible_after = fa;
        fn keep<T: Clone>(own: &mut Option<T>, earlier: &Option<T>) {
            if own.is_none() {
                own.clone_from(earlier);
            }
        }
        keep(&mut self.global_restart, &earlier.global_restart);
        keep(&mut self.basin_fallback, &earlier.basin_fallback);
        keep(&mut self.cheaper_basin, &earlier.cheaper_basin);
        keep(&mut self.polish_rounds, &earlier.polish_rounds);
        keep(&mut self.polish, &earlier.polish);
    }
}

/// The second global stage of [`RoundsReport::global_restart`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GlobalRestart {
    /// Whether its result passed the dense check (and so was kept).
    pub feasible: bool,
    /// Objective evaluations it spent (swarm, refinement and its rounds).
    pub evaluations: u64,
}

/// The outcome of the rounds: the problem with its constraint points, the final decision,
/// and its dense-check rows and check (uniform clock).
#[derive(Debug, Clone)]
pub struct RoundsOutcome {
    /// The problem with the constraint points that were added.
    pub problem: Problem,
    /// The final decision.
    pub decision: Vec<f64>,
    /// Its dense-check rows and check (under the time-optimal timing, of its final timing).
    pub checked: Option<(Vec<EvaluatedRow>, DenseCheck)>,
    /// What happened.
    pub report: RoundsReport,
}

impl RoundsOutcome {
    /// Whether the last dense check passed (`false` when there was none).
    pub(crate) fn feasible(&self) -> bool {
        self.checked.as_ref().is_some_and(|(_, c)| c.feasible)
    }

    /// The pseudo-cost of the final decision on the problem with its constraint points.
    pub(crate) fn final_cost(&self) -> f64 {
        self.problem.evaluate(&self.decision).pseudo_cost
    }
}

/// The instants (fractions of the travel time) where a dense check of `clock` found a
/// limit broken that a constraint point prices: under a timed clock the geometric limits
/// (its own timing prices the rest), under the uniform clock all of them.
pub(crate) fn violating_points(
    problem: &Problem,
    rows: &[EvaluatedRow],
    check: &DenseCheck,
    clock: &Clock,
) -> Vec<f64> {
    let which = match clock {
        Clock::Timed(..) => PointLimits::Geometric,
        Clock::Uniform(_) => PointLimits::All,
    };
    instants::violating_instants_with(problem, rows, check, which, |t| clock.s_at(t))
}

/// Run the constraint-point rounds from `incumbent` (the optimiser's best).
pub fn constraint_rounds(problem: &Problem, incumbent: Vec<f64>) -> RoundsOutcome {
    let max_rounds = problem.task().resolution.constraint_rounds;
    let mut report = RoundsReport::none_yet(max_rounds);
    let mut current = problem.clone();
    let mut decision = problem.project(&incumbent);
    let (rows, c, mut clock) = final_plan::rounds_check(&current, &decision);
    let mut checked = (rows, c);
    report.feasible_after.push(checked.1.feasible);
    // Points the problem already carries (a restart after earlier rounds) stay in use.
    let mut points: Vec<f64> = problem.constraint_points().to_vec();
    for round in 0..max_rounds {
        if checked.1.feasible {
            break;
        }
        let new = violating_points(&current, &checked.0, &checked.1, &clock);
        if new.is_empty() {
            break; // nothing to add that the penalties could see (e.g. singular samples only)
        }
        points = points::merge_points(&points, new);
        // The points' margin doubles each round (capped at MAX_POINT_MARGIN): a peak that
        // reappeared next to a point after the last round is pushed further inside.
        let margin = (problem.task().resolution.point_margin * f64::from(1u32 << round.min(16)))
            .min(MAX_POINT_MARGIN);
        current = problem.with_constraint_points(points.clone(), margin);
        let (next, evals) = reoptimise(&current, &decision, round);
        report.evaluations += evals;
        report.rounds += 1;
        decision = next;
        let (rows, c, next_clock) = final_plan::rounds_check(&current, &decision);
        (checked, clock) = ((rows, c), next_clock);
        report.feasible_after.push(checked.1.feasible);
    }
    report.points = points;
    RoundsOutcome {
        problem: current,
        decision,
        checked: Some(checked),
        report,
    }
}

/// One local re-optimisation from `incumbent` on `problem` (which carries the constraint
/// points): a short swarm ([`REOPT_PARTICLES`] × [`REOPT_ITERATIONS`]) in the box of
/// half-width [`LOCAL_BOX_FRACTION`] of the full range around the incumbent (clipped to
/// the problem's box), with the incumbent as particle 0, seeded by the task's seed and
/// the round. Returns the best decision and the evaluations spent. Deterministic for any
/// thread count (the swarm is).
pub fn reoptimise(problem: &Problem, incumbent: &[f64], round: usize) -> (Vec<f64>, u64) {
    let full = problem.bounds();
    let (lo, hi): (Vec<f64>, Vec<f64>) = (0..full.dim())
        .map(|k| {
            let (l, u) = (full.lower()[k], full.upper()[k]);
            let h = LOCAL_BOX_FRACTION * (u - l);
            let x = incumbent[k].clamp(l, u);
            ((x - h).max(l), (x + h).min(u))
        })
        .unzip();
    let Ok(bounds) = pso::Bounds::new(lo, hi) else {
        return (incumbent.to_vec(), 0);
    };
    let mut settings = search_settings::swarm(&task::default_optimizer());
    settings.particles = REOPT_PARTICLES;
    settings.max_iterations = REOPT_ITERATIONS;
    settings.stall = None;
    settings.target_cost = None;
    settings.max_evaluations = None;
    settings.chapter_stop = None;
    settings.seed = problem
        .task()
        .seed
        .wrapping_add(0x5EED_0000)
        .wrapping_add(round as u64);
    let guess = incumbent
        .iter()
        .enumerate()
        .map(|(k, &x)| x.clamp(bounds.lower()[k], bounds.upper()[k]))
        .collect::<Vec<_>>();
    let mut solver = pso::Solver::new(&settings, &bounds).initial_guess(guess);
    match solver.run(problem) {
        Ok(r) => {
            // The incumbent was particle 0, so the best is never worse; keep the
            // incumbent on a tie so a round without progress changes nothing.
            if problem.evaluate(&r.best_position).pseudo_cost
                < problem.evaluate(incumbent).pseudo_cost
            {
                (problem.project(&r.best_position), r.evaluations)
            } else {
                (problem.project(incumbent), r.evaluations)
            }
        }
        Err(_) => (problem.project(incumbent), 0),
    }
}

#[cfg(test)]
mod tests {
    use crate::model::problem::Problem;
    use task::Task;
    use task::TaskError;

    fn task(extra: &str) -> Result<Task, TaskError> {
        let robot =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/robots/chapter.json");
        let text = format!(
            r#"{{"robot": "{}", "start": [1.6, 0.2, 0.6, 0, 0, 0], "goal": [0.8, 0.1, 0.4, 0, 0, 0],
                "time": {{"free": {{"min": 1.0, "max": 30.0}}}}{extra}}}"#,
            robot.display()
        );
        let t: Task = Task::parse(&text)?;
        t.validate()?;
        Ok(t)
    }

    fn field_of(e: TaskError) -> String {
        match e {
            TaskError::Invalid { field, .. } => field,
            TaskError::ParseAt { path, .. } => path,
            other => panic!("unexpected error {other}"),
        }
    }

    #[test]
    fn new_fields_are_validated_by_name() {
        for (extra, field) in [
            (
                r#", "resolution": {"point_margin": 0.5}"#,
                "resolution.point_margin",
            ),
            (
                r#", "resolution": {"point_margin": -0.1}"#,
                "resolution.point_margin",
            ),
            (
                r#", "resolution": {"constraint_rounds": 51}"#,
                "resolution.constraint_rounds",
            ),
            (
                r#", "resolution": {"constraint_rounds": -1}"#,
                "resolution.constraint_rounds",
            ),
            (r#", "search": {"box": "sphere"}"#, "search.box"),
            (
                r#", "resolution": {"refine_subdivision": 0}"#,
                "resolution.refine_subdivision",
            ),
            (
                r#", "resolution": {"refine_subdivision": 17}"#,
                "resolution.refine_subdivision",
            ),
        ] {
            let e = task(extra).expect_err(extra);
            assert_eq!(field_of(e), field, "{extra}");
        }
        let t = task(r#", "search": {"box": "margin"}, "resolution": {"constraint_rounds": 0}"#)
            .unwrap();
        assert_eq!(t.search.resolved(&t.timing), task::SearchBox::Margin);
        // Defaults (docs/log/planner.md measures them).
        let t = task("").unwrap();
        assert_eq!(t.search.resolved(&t.timing), task::SearchBox::Workspace);
        let t = task(r#", "cost": "time", "timing": "time-optimal""#).unwrap();
        assert_eq!(t.search.resolved(&t.timing), task::SearchBox::Margin);
        assert_eq!(t.resolution.check_samples, 20001);
        assert_eq!(
            t.resolution.refine_subdivision,
            task::DEFAULT_REFINE_SUBDIVISION
        );
        assert_eq!(
            t.resolution.constraint_rounds,
            task::DEFAULT_CONSTRAINT_ROUNDS
        );
    }

    #[test]
    fn on_bound_names_the_coordinates_at_their_bounds() {
        let t = task(r#", "search": {"box": "margin"}"#).unwrap();
        let robot = dynamics::Robot::from_file(&t.robot).unwrap();
        let p = Problem::new(t, robot).unwrap();
        assert_eq!(
            p.coordinate_names(),
            ["P3.x", "P3.y", "P3.z", "P4.x", "P4.y", "P4.z", "t_f"]
        );
        let b = p.bounds();
        let mut d: Vec<f64> = (0..b.dim())
            .map(|k| 0.5 * (b.lower()[k] + b.upper()[k]))
            .collect();
        assert!(p.on_bound(&d).is_empty());
        d[2] = b.upper()[2];
        d[6] = b.lower()[6];
        assert_eq!(p.on_bound(&d), ["P3.z", "t_f"]);
    }

    #[test]
    fn the_margin_box_is_the_old_box() {
        let t = task(r#", "search": {"box": "margin", "position_margin": 0.6}"#).unwrap();
        let robot = dynamics::Robot::from_file(&t.robot).unwrap();
        let p = Problem::new(t, robot).unwrap();
        // x: start 1.6, goal 0.8, widened by 0.6.
        assert!((p.bounds().lower()[0] - 0.2).abs() < 1e-12);
        assert!((p.bounds().upper()[0] - 2.2).abs() < 1e-12);
    }
}
