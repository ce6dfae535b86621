//! Dense post-check of a planned trajectory: every limit, and `det(Jacob)` sign changes
//! and near-zeros, on a grid much finer than the Simpson nodes.

use rayon::prelude::*;
use serde::Serialize;

use crate::base::extreme::Extreme;
use crate::base::extreme::NEAR_ZERO_DET_FRACTION;
use crate::base::extreme::near_zero_det_threshold;
use crate::base::trajectory::EvaluatedRow;
use crate::base::trajectory::TrajectoryRow;
use crate::check::time_scaling;
use crate::check::time_scaling::TimeScaling;
use crate::model::actuation;
use crate::model::actuation::ActuatorCheck;
use crate::model::machine;
use crate::model::machine::InterferenceCheck;
use crate::model::machine::JointsCheck;
use crate::model::problem::Problem;
use crate::model::problem::points::DetRefined;
use task::LengthMeasure;

/// Worst margin of each constraint: limit minus worst value (negative = violated).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Margins {
    /// `min l − l_min`, m.
    pub l_min: f64,
    /// `l_max − max l`, m.
    pub l_max: f64,
    /// `l̇_max − max |l̇|`, m/s.
    pub ldot_max: f64,
    /// `l̈_max − max |l̈|`, m/s².
    pub lddot_max: f64,
    /// `f_max − max |f|`, N.
    pub f_max: f64,
}

/// The result of the dense post-check.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DenseCheck {
    /// Number of samples.
    pub samples: usize,
    /// Everything within limits, no singular sample, no sign change or near-zero of det.
    pub feasible: bool,
    /// Human-readable list of what is violated (empty when feasible).
    pub violations: Vec<String>,
    /// Largest `|f_i|`.
    pub max_force: Extreme,
    /// Largest `|f_i|` per leg, N.
    pub max_force_per_leg: [f64; 6],
    /// Smallest `|det(Jacob)|` (leg 0).
    pub min_abs_det: Extreme,
    /// `det(Jacob)` at the start.
    pub det_start: f64,
    /// Sign changes of `det(Jacob)` between consecutive samples.
    pub det_sign_changes: usize,
    /// Samples where the inverse dynamics failed.
    pub singular_samples: usize,
    /// Shortest length (whole leg or stroke, as the limits say).
    pub min_length: Extreme,
    /// Longest length.
    pub max_length: Extreme,
    /// `[min, max]` length per leg.
    pub length_range_per_leg: [[f64; 2]; 6],
    /// Largest `|l̇_i|`.
    pub max_ldot: Extreme,
    /// Largest `|l̈_i|`.
    pub max_lddot: Extreme,
    /// Worst margins.
    pub margins: Margins,
    /// Passive-joint angles (robots with joint limits only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub joints: Option<JointsCheck>,
    /// Leg interference (robots with leg radii only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub interference: Option<InterferenceCheck>,
    /// The continuous singularity test (golden-section refinement of `det(Jacob)`
    /// between samples); absent when only the samples were checked.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub det_refined: Option<DetRefined>,
    /// Electrical energy, force–speed envelope and thermal margins (robots with actuator
    /// data only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub actuator: Option<ActuatorCheck>,
    /// How much slower or faster the plan's clock may run, uniformly, with every sample
    /// within `l̇_max`, `l̈_max` and `f_max` (check/time_scaling.rs); absent when a sample is
    /// beyond one of them as planned, or a pose cannot be held at rest (singular). Formed
    /// by [`check`] only under `limits.clock_tolerance`; a plan's and a re-timing's final
    /// check always has it (when it exists).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub time_scaling: Option<TimeScaling>,
}

fn worst(e: &mut Extreme, value: f64, leg: usize, t: f64, larger: bool) {
    if (larger && value > e.value) || (!larger && value < e.value) {
        *e = Extreme { value, leg, t };
    }
}

/// Sample the decision's path at `n` uniform times and run the inverse dynamics at each.
/// Returns the rows that succeeded and the number that failed.
///
/// The samples are evaluated in parallel (rayon) and collected in time order; each is a
/// function of its own instant only, so the result is the same for any thread count.
pub fn sample(problem: &Problem, decision: &[f64], n: usize) -> (Vec<EvaluatedRow>, usize) {
    let spline = problem.spline(decision);
    let dim = problem.dim();
    let tf = spline.tf();
    let evaluated: Vec<Option<EvaluatedRow>> = (0..n)
        .into_par_iter()
        .map_init(
            || (vec![0.0; dim], vec![0.0; dim], vec![0.0; dim]),
            |(p, v, a), k| {
                let t = tf * k as f64 / (n - 1) as f64;
                spline.position(t, p).expect("t in range");
                spline.velocity(t, v).expect("t in range");
                spline.acceleration(t, a).expect("t in range");
                let (x, xd, xdd) = problem.task_state(p, v, a);
                problem
                    .robot()
                    .inverse_dynamics(&x, &xd, &xdd)
                    .ok()
                    .map(|id| EvaluatedRow {
                        row: TrajectoryRow { t, x, xd, xdd },
                        id,
                    })
            },
        )
        .collect();
    let failed = evaluated.iter().filter(|r| r.is_none()).count();
    (evaluated.into_iter().flatten().collect(), failed)
}

/// Check sampled rows against the problem's limits.
pub fn check(problem: &Problem, rows: &[EvaluatedRow], failed: usize) -> DenseCheck {
    let lim = problem.task().limits;
    let offset = |i: usize| match lim.length_applies_to {
        LengthMeasure::Leg => 0.0,
        LengthMeasure::Stroke => problem.robot().legs()[i].upper_length,
    };
    let neg = Extreme {
        value: f64::NEG_INFINITY,
        leg: 0,
        t: 0.0,
    };
    let pos = Extreme {
        value: f64::INFINITY,
        leg: 0,
        t: 0.0,
    };
    let (mut max_f, mut min_det, mut min_l, mut max_l, mut max_ld, mut max_ldd) =
        (neg, pos, pos, neg, neg, neg);
    let mut per_leg_f = [0.0f64; 6];
    let mut ranges = [[f64::INFINITY, f64::NEG_INFINITY]; 6];
    let mut sign_changes = 0;
    let mut prev_det: Option<f64> = None;
    for r in rows {
        let id = &r.id;
        let t = r.row.t;
        for i in 0..6 {
            let l = id.lengths[i] - offset(i);
            worst(&mut max_f, id.forces[i].abs(), i + 1, t, true);
            worst(&mut min_l, l, i + 1, t, false);
            worst(&mut max_l, l, i + 1, t, true);
            worst(&mut max_ld, id.rates[i].abs(), i + 1, t, true);
            worst(&mut max_ldd, id.accelerations[i].abs(), i + 1, t, true);
            per_leg_f[i] = per_leg_f[i].max(id.forces[i].abs());
            ranges[i][0] = ranges[i][0].min(l);
            ranges[i][1] = ranges[i][1].max(l);
        }
        worst(&mut min_det, id.det_jacobian.abs(), 0, t, false);
        if let Some(p) = prev_det {
            if p.signum() != id.det_jacobian.signum() {
                sign_changes += 1;
            }
        }
        prev_det = Some(id.det_jacobian);
    }
    let margins = Margins {
        l_min: min_l.value - lim.l_min,
        l_max: lim.l_max - max_l.value,
        ldot_max: lim.ldot_max - max_ld.value,
        lddot_max: lim.lddot_max - max_ldd.value,
        f_max: lim.f_max - max_f.value,
    };
    let det_start = rows.first().map(|r| r.id.det_jacobian).unwrap_or(f64::NAN);
    let det_end = rows.last().map(|r| r.id.det_jacobian).unwrap_or(f64::NAN);
    let mut violations = Vec::new();
    // Margins are compared with a relative tolerance of 1e-9 of the limit: the spline's
    // end positions are exact only to an ulp.
    let mut over = |name: &str, margin: f64, limit: f64, e: &Extreme, unit: &str| {
        if margin < -1e-9 * limit.abs().max(1.0) {
            violations.push(format!(
                "{name}: worst {:.6} {unit} at t = {:.3} s on leg {} exceeds the limit {limit} {unit} by {:.6}",
                e.value, e.t, e.leg, -margin
            ));
        }
    };
    over("l_min", margins.l_min, lim.l_min, &min_l, "m");
    over("l_max", margins.l_max, lim.l_max, &max_l, "m");
    over("ldot_max", margins.ldot_max, lim.ldot_max, &max_ld, "m/s");
    over(
        "lddot_max",
        margins.lddot_max,
        lim.lddot_max,
        &max_ldd,
        "m/s^2",
    );
    over("f_max", margins.f_max, lim.f_max, &max_f, "N");
    if failed > 0 {
        violations.push(format!(
            "{failed} samples are singular (inverse dynamics failed)"
        ));
    }
    if sign_changes > 0 {
        violations.push(format!(
            "det(Jacob) changes sign {sign_changes} times: the path crosses a singularity"
        ));
    }
    let near = near_zero_det_threshold(det_start, det_end);
    if min_det.value < near {
        violations.push(format!(
            "|det(Jacob)| falls to {:e} at t = {:.3} s, below {NEAR_ZERO_DET_FRACTION} of its smaller end value",
            min_det.value, min_det.t
        ));
    }
    let (joints, interference) = machine::dense(problem.robot(), rows, &mut violations);
    let actuator = actuation::dense(problem.robot(), rows, &mut violations);
    // One more inverse dynamics per sample: only where a tolerance asks for it. The
    // plan's and the re-timing's final checks get it anyway (`time_scaling::fill`); the
    // many checks of the rounds and the repairs do not need it.
    let time_scaling = if lim.clock_tolerance > 0.0 {
        time_scaling::of_problem(problem, rows)
    } else {
        None
    };
    clock_tolerance_violations(lim.clock_tolerance, time_scaling.as_ref(), &mut violations);
    DenseCheck {
        samples: rows.len() + failed,
        feasible: violations.is_empty(),
        violations,
        max_force: max_f,
        max_force_per_leg: per_leg_f,
        min_abs_det: min_det,
        det_start,
        det_sign_changes: sign_changes,
        singular_samples: failed,
        min_length: min_l,
        max_length: max_l,
        length_range_per_leg: ranges,
        max_ldot: max_ld,
        max_lddot: max_ldd,
        margins,
        joints,
        interference,
        det_refined: None,
        actuator,
        time_scaling,
    }
}

/// `limits.clock_tolerance` δ > 0: the plan must keep its limits on a clock `1 + δ` slower
/// and `1 + δ` faster (to the check's relative 1e-9).
fn clock_tolerance_violations(
    tol: f64,
    scaling: Option<&TimeScaling>,
    violations: &mut Vec<String>,
) {
    if tol <= 0.0 {
        return;
    }
    let need = (1.0 + tol) * (1.0 - 1e-9);
    let Some(s) = scaling else {
        violations.push(format!(
            "clock_tolerance: not met (a sample is beyond ldot_max, lddot_max or f_max as \
             planned, or a pose is singular), asked for 1 + {tol}"
        ));
        return;
    };
    if let (Some(k), Some(b)) = (s.max_slowdown, s.slowdown_bound) {
        if k < need {
            violations.push(format!(
                "clock_tolerance: f_max holds on a clock at most {k:.6} times slower (leg {} \
                 at t = {:.3} s, where holding still takes {:.1} N), less than 1 + {tol}",
                b.leg, b.t, b.value
            ));
        }
    }
    if s.max_speedup < need {
        violations.push(format!(
            "clock_tolerance: the limits hold on a clock at most {:.6} times faster, less \
             than 1 + {tol}",
            s.max_speedup
        ));
    }
}

/// Give a final dense check its `time_scaling` from the check's own rows, when
/// [`check()`] did not form it (it does only under a clock tolerance). Called
/// where a check is final: the plan's (plan/pipeline.rs) and the public
/// `retime::retime`'s, not by the final timing's own re-timings (the probe for
/// the rate, the slow-down tries, the mixed cost's candidates), which keep one of theirs.
pub(crate) fn fill(problem: &Problem, rows: &[EvaluatedRow], check: &mut DenseCheck) {
    if check.time_scaling.is_none() && problem.task().limits.clock_tolerance <= 0.0 {
        check.time_scaling = time_scaling::of_problem(problem, rows);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use task::Task;

    /// The chapter's robot (joint limits, leg capsules, actuators: every part of the
    /// dense check runs) on the minimum-force task's start and goal.
    fn problem(extra: &str) -> Problem {
        let robot =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/robots/chapter.json");
        let text = format!(
            r#"{{"robot": "{}", "start": [1.6, 0.2, 0.6, 0, 0, 0], "goal": [0.8, 0.1, 0.4, 0, 0, 0],
                "time": {{"fixed": 20.0}}, "optimizer": {{"particles": 6, "max_iterations": 4}},
                "refine": false{extra}}}"#,
            robot.display()
        );
        let task: Task = Task::parse(&text).unwrap();
        task.validate().unwrap();
        let robot = dynamics::Robot::from_file(&task.robot).unwrap();
        Problem::new(task, robot).unwrap()
    }

    /// A curved path through the search box (not the straight line: every leg moves).
    fn decision(p: &Problem) -> Vec<f64> {
        let b = p.bounds();
        (0..b.dim())
            .map(|k| b.lower()[k] + (0.3 + 0.1 * k as f64) * (b.upper()[k] - b.lower()[k]))
            .collect()
    }

    use crate::test_pool::in_pool;

    #[test]
    fn parallel_dense_check_is_the_sequential_one_for_any_thread_count() {
        let p = problem("");
        let d = decision(&p);
        let n = 2001;
        // The reference: one plain loop over the instants, as the check was written before
        // it ran in parallel.
        let spline = p.spline(&d);
        let mut want = Vec::new();
        for k in 0..n {
            let t = spline.tf() * k as f64 / (n - 1) as f64;
            let (mut a, mut b, mut c) = (vec![0.0; 3], vec![0.0; 3], vec![0.0; 3]);
            spline.position(t, &mut a).unwrap();
            spline.velocity(t, &mut b).unwrap();
            spline.acceleration(t, &mut c).unwrap();
            let (x, xd, xdd) = p.task_state(&a, &b, &c);
            let id = p.robot().inverse_dynamics(&x, &xd, &xdd).unwrap();
            want.push(EvaluatedRow {
                row: TrajectoryRow { t, x, xd, xdd },
                id,
            });
        }
        let run = |threads| {
            in_pool(threads, || {
                let (rows, failed) = sample(&p, &d, n);
                let mut c = check(&p, &rows, failed);
                crate::check::instants::apply_det_refinement(&p, &d, &mut c);
                (rows, c)
            })
        };
        let (rows1, check1) = run(1);
        assert_eq!(rows1, want, "rows in time order, bit for bit");
        assert!(check1.joints.is_some() && check1.interference.is_some());
        assert!(check1.actuator.is_some() && check1.det_refined.is_some());
        for threads in [2, 3] {
            let (rows, c) = run(threads);
            assert_eq!(rows, rows1, "{threads} threads");
            assert_eq!(c, check1, "{threads} threads");
        }
    }

    #[test]
    fn plan_rows_are_output_samples_uniform_instants_and_the_check_keeps_its_density() {
        let p = problem(r#", "resolution": {"check_samples": 301, "output_samples": 11}"#);
        let plan = crate::plan(&p, |_| {}).unwrap();
        assert_eq!(plan.check.samples, 301);
        assert_eq!(plan.output_samples, 11);
        assert_eq!(plan.rows.len(), 11);
        let tf = plan.evaluation.travel_time;
        assert_eq!(plan.rows[0].row.t, 0.0);
        assert_eq!(plan.rows[10].row.t, tf);
        for (k, r) in plan.rows.iter().enumerate() {
            assert_eq!(r.row.t, tf * k as f64 / 10.0);
        }
        // The rows are the path's: the same as sampling the final decision directly.
        assert_eq!(plan.rows, sample(&p, &plan.decision, 11).0);
        let s = serde_json::to_value(plan.summary(&p)).unwrap();
        assert_eq!(s["output_samples"], 11);
        assert_eq!(s["check"]["samples"], 301);
        // Equal densities: the check's own rows are written.
        let p = problem(r#", "resolution": {"check_samples": 101, "output_samples": 101}"#);
        let plan = crate::plan(&p, |_| {}).unwrap();
        assert_eq!(plan.rows.len(), 101);
        assert_eq!(plan.rows, sample(&p, &plan.decision, 101).0);
    }

    #[test]
    fn output_samples_defaults_to_2001_and_is_validated_by_name() {
        assert_eq!(problem("").task().resolution.output_samples, 2001);
        let robot =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/robots/chapter.json");
        for (n, problem) in [
            (1, "must be at least 2, got 1"),
            (0, "must be at least 2, got 0"),
        ] {
            let text = format!(
                r#"{{"robot": "{}", "start": [1.6, 0.2, 0.6, 0, 0, 0], "goal": [0.8, 0.1, 0.4, 0, 0, 0],
                    "resolution": {{"output_samples": {n}}}}}"#,
                robot.display()
            );
            let e = Task::parse(&text).and_then(|t| t.validate()).unwrap_err();
            assert_eq!(
                e.to_string(),
                format!("task field `resolution.output_samples`: {problem}")
            );
        }
    }
}
