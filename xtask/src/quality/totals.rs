//! The totals under `cargo xtask quality`'s table: what the goals of issue 36 are judged
//! by, over every task of the run (generated or shipped).
//!
//! Per task, the best cost any run found (at any budget, or the reference's); then over
//! the runs at the default budget (`factor` 1): how many were feasible on the dense check
//! and how many of the tasks where any run was feasible had every default run feasible;
//! the median, 90th percentile and worst of the runs' gaps to their task's best; the
//! median wall time, for the uniform clock and the time-optimal timing apart; the tasks no
//! run made feasible, with what their runs violated.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use super::outcome::Run;
use super::reference::Reference;

/// The totals as text (empty when there are no runs).
pub(crate) fn summary(runs: &[Run], reference: Option<&Reference>) -> String {
    let t = totals(runs, reference);
    if t.runs == 0 {
        return String::new();
    }
    let mut s = String::new();
    let _ = writeln!(
        s,
        "totals over {} tasks at the default budget: {}/{} runs feasible; {}/{} tasks with a feasible plan had every default run feasible",
        t.tasks, t.feasible_runs, t.runs, t.all_feasible_tasks, t.feasible_tasks
    );
    let _ = writeln!(
        s,
        "gap to the task's best: median {:.3} %, 90th percentile {:.3} %, worst {:.3} % ({})",
        t.gap_median, t.gap_p90, t.gap_worst, t.worst_task
    );
    let wall = |v: Option<f64>| v.map_or("-".to_string(), |w| format!("{w:.3} s"));
    let _ = writeln!(
        s,
        "median wall: uniform clock {}, time-optimal {}",
        wall(t.wall_uniform),
        wall(t.wall_time_optimal)
    );
    for (task, why) in &t.infeasible {
        let _ = writeln!(s, "no feasible plan: {task}: {why}");
    }
    s
}

/// The numbers of [`summary`].
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Totals {
    pub(crate) tasks: usize,
    pub(crate) runs: usize,
    pub(crate) feasible_runs: usize,
    /// Tasks where some run (any budget) was feasible.
    pub(crate) feasible_tasks: usize,
    /// Of those, the tasks whose every default run was feasible.
    pub(crate) all_feasible_tasks: usize,
    /// Gaps of the default runs to their task's best, per cent.
    pub(crate) gap_median: f64,
    pub(crate) gap_p90: f64,
    pub(crate) gap_worst: f64,
    pub(crate) worst_task: String,
    pub(crate) wall_uniform: Option<f64>,
    pub(crate) wall_time_optimal: Option<f64>,
    /// Tasks no run made feasible, with the violations of their first run.
    pub(crate) infeasible: Vec<(String, String)>,
}

/// [`Totals`] of the runs. Groups are tasks (the control-point and Simpson variants of
/// one task count as tasks of their own, as in the table).
pub(crate) fn totals(runs: &[Run], reference: Option<&Reference>) -> Totals {
    let key = |r: &Run| (r.task.clone(), r.control_points, r.simpson);
    let mut groups: BTreeMap<(String, usize, usize), Vec<&Run>> = BTreeMap::new();
    for r in runs {
        groups.entry(key(r)).or_default().push(r);
    }
    let mut gaps: Vec<(f64, String)> = Vec::new();
    let (mut wall_u, mut wall_t) = (Vec::new(), Vec::new());
    let (mut n_runs, mut feasible_runs, mut feasible_tasks, mut all_feasible) = (0, 0, 0, 0);
    let mut infeasible = Vec::new();
    for (k, g) in &groups {
        let best = match reference.and_then(|r| r.get(k)) {
            Some(b) => b.cost,
            None => g
                .iter()
                .filter(|r| r.feasible)
                .map(|r| r.cost)
                .fold(f64::INFINITY, f64::min),
        };
        let default: Vec<&&Run> = g.iter().filter(|r| r.factor == 1).collect();
        n_runs += default.len();
        feasible_runs += default.iter().filter(|r| r.feasible).count();
        if g.iter().any(|r| r.feasible) {
            feasible_tasks += 1;
            if default.iter().all(|r| r.feasible) {
                all_feasible += 1;
            }
        } else {
            infeasible.push((k.0.clone(), g[0].violations.clone()));
        }
        for r in &default {
            if best.is_finite() {
                // An infeasible run's pseudo-cost carries its penalty: a gap like any
                // other, usually a large one.
                gaps.push((
                    100.0 * (r.cost - best) / best.abs().max(f64::MIN_POSITIVE),
                    k.0.clone(),
                ));
            }
            if r.time_optimal {
                wall_t.push(r.wall_s);
            } else {
                wall_u.push(r.wall_s);
            }
        }
    }
    gaps.sort_by(|a, b| a.0.total_cmp(&b.0));
    let values: Vec<f64> = gaps.iter().map(|g| g.0).collect();
    let worst = gaps.last().cloned().unwrap_or((f64::NAN, String::new()));
    Totals {
        tasks: groups.len(),
        runs: n_runs,
        feasible_runs,
        feasible_tasks,
        all_feasible_tasks: all_feasible,
        gap_median: quantile(&values, 0.5),
        gap_p90: quantile(&values, 0.9),
        gap_worst: worst.0,
        worst_task: worst.1,
        wall_uniform: median_of(wall_u),
        wall_time_optimal: median_of(wall_t),
        infeasible,
    }
}

/// The `q` quantile of sorted values by linear interpolation between order statistics
/// (NaN for none).
fn quantile(sorted: &[f64], q: f64) -> f64 {
    match sorted.len() {
        0 => f64::NAN,
        n => {
            let pos = q * (n - 1) as f64;
            let (i, frac) = (pos.floor() as usize, pos.fract());
            let next = sorted[(i + 1).min(n - 1)];
            sorted[i] + frac * (next - sorted[i])
        }
    }
}

fn median_of(mut v: Vec<f64>) -> Option<f64> {
    v.sort_by(f64::total_cmp);
    (!v.is_empty()).then(|| quantile(&v, 0.5))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(task: &str, factor: u32, seed: u64, feasible: bool, cost: f64, timed: bool) -> Run {
        Run {
            task: task.into(),
            control_points: 10,
            simpson: 4,
            factor,
            seed,
            feasible,
            cost,
            swarm_cost: cost,
            refine_cost: cost,
            wall_s: if timed { 3.0 } else { 1.0 } * seed as f64,
            refine_wall_s: 0.0,
            time_optimal: timed,
            violations: if feasible {
                String::new()
            } else {
                "f_max".into()
            },
        }
    }

    #[test]
    fn gaps_are_to_the_best_feasible_run_at_any_budget_and_walls_split_by_timing() {
        let runs = vec![
            // a: best 100 at the larger budget; default runs 101, 102, 110 (infeasible).
            run("a", 1, 1, true, 101.0, false),
            run("a", 1, 2, true, 102.0, false),
            run("a", 1, 3, false, 110.0, false),
            run("a", 10, 1, true, 100.0, false),
            // b: the infeasible 1.0 is not the best; the best is 2.0.
            run("b", 1, 1, true, 2.0, true),
            run("b", 1, 2, false, 1.0, true),
            // c: never feasible.
            run("c", 1, 1, false, 5.0, false),
        ];
        let t = totals(&runs, None);
        assert_eq!((t.tasks, t.runs, t.feasible_runs), (3, 6, 3));
        assert_eq!((t.feasible_tasks, t.all_feasible_tasks), (2, 0));
        // Gaps of the default runs with a best: a 1, 2, 10 %; b 0, −50 %.
        let mut g = vec![1.0, 2.0, 10.0, 0.0, -50.0];
        g.sort_by(f64::total_cmp);
        assert!((t.gap_median - 1.0).abs() < 1e-12, "{t:?}");
        assert!((t.gap_p90 - quantile(&g, 0.9)).abs() < 1e-12);
        assert!((t.gap_worst - 10.0).abs() < 1e-12);
        assert_eq!(t.worst_task, "a");
        // Uniform walls 1, 2, 3, 1 (a's default runs and c) → 1.5; timed 3, 6 → 4.5.
        assert_eq!(t.wall_uniform, Some(1.5));
        assert_eq!(t.wall_time_optimal, Some(4.5));
        assert_eq!(t.infeasible, vec![("c".to_string(), "f_max".to_string())]);
        let text = summary(&runs, None);
        assert!(text.contains("3/6 runs feasible"), "{text}");
        assert!(text.contains("no feasible plan: c: f_max"), "{text}");
    }

    #[test]
    fn quantiles_interpolate_between_order_statistics() {
        assert_eq!(quantile(&[1.0, 2.0, 3.0, 4.0, 5.0], 0.5), 3.0);
        assert!((quantile(&[0.0, 10.0], 0.9) - 9.0).abs() < 1e-12);
        assert!(quantile(&[], 0.5).is_nan());
        assert_eq!(quantile(&[7.0], 0.9), 7.0);
    }
}
