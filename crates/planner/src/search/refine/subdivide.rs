//! The subdivided refinement (`resolution.refine_subdivision`, issue 9): when the refined
//! point breaks a limit between the Simpson nodes on the dense check, the refinement runs
//! again from the same starts with every limit also priced at `subdivision − 1` evenly
//! spaced instants inside each Simpson interval (as constraint points, at
//! `resolution.point_margin`), so the CMA-ES finds the optimum of the better-resolved
//! problem instead of leaving a between-node peak to the constraint-point rounds, whose
//! short local swarm repairs it at a cost (docs/log/planner.md, "Subdivided refinement").
//!
//! Under the uniform clock only: under `"timing": "time-optimal"` every point would join
//! every candidate's timing grid, and the rounds there work from the final timing.

use crate::search::refine::SubdivisionReport;

use crate::base::search_settings;
use crate::model::problem::Problem;
use crate::model::problem::points;
use crate::search::refine::Acceptance;
use crate::search::refine::RefineSpec;
use crate::search::refine::RefinedWithAlternatives;
use crate::search::refine::dense_feasible;
use crate::search::refine::refine_with;

/// The path parameters `s` of the subdivision: `subdivision − 1` evenly spaced instants
/// inside each of the problem's Simpson intervals (the nodes themselves are priced
/// already), with the problem's own constraint points kept; sorted, without duplicates.
pub(crate) fn subdivision_points(problem: &Problem) -> Vec<f64> {
    let sub = problem.task().resolution.refine_subdivision.max(1);
    let n = problem.n_segments() * problem.task().resolution.simpson_intervals * sub;
    points::merge_points(
        problem.constraint_points(),
        (1..n).filter(|i| i % sub != 0).map(|i| i as f64 / n as f64),
    )
}

/// The refinement again on the subdivided problem, from `starts`, when it applies
/// (refinement on, `refine_subdivision` > 1, uniform clock) and `refined` fails the dense
/// check; `None` otherwise. The result is the kept point, the report of that run and its
/// other candidates (as [`crate::search::refine::refine_keeping_alternatives`]), and the summary's
/// [`SubdivisionReport`].
///
/// # Errors
/// As [`crate::search::refine::refine_keeping_alternatives`].
pub(crate) fn refine_subdivided(
    problem: &Problem,
    starts: &[Vec<f64>],
    refined: &[f64],
) -> Result<Option<(RefinedWithAlternatives, SubdivisionReport)>, pso::PsoError> {
    let RefineSpec::On(settings) = &problem.task().refine else {
        return Ok(None);
    };
    if problem.task().resolution.refine_subdivision <= 1
        || !matches!(problem.task().timing, task::TimingSpec::Uniform)
        || starts.is_empty()
        || dense_feasible(problem, refined)
    {
        return Ok(None);
    }
    let points = subdivision_points(problem);
    let subdivided = problem.with_constraint_points(points.clone(), problem.point_margin());
    let (x, report, others) = refine_with(
        &subdivided,
        starts,
        search_settings::cmaes(settings),
        &problem.task().search.extra_sigmas,
        problem.task().search.continuation.as_ref(),
        Acceptance::DenseCheck,
    )?;
    let summary = SubdivisionReport {
        points: points.len(),
        cost_after: report.cost_after,
        evaluations: report.evaluations,
        feasible: dense_feasible(problem, &x),
        wall_time_s: report.wall_time_s,
    };
    Ok(Some(((x, report, others), summary)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::problem::points::tests::TIME_PLAN;
    use crate::model::problem::points::tests::force_peaks;
    use crate::model::problem::points::tests::problem_on;

    /// The shipped `time` plan's path in `t_f` seconds.
    fn path(t_f: f64) -> Vec<f64> {
        let mut d = TIME_PLAN.to_vec();
        d.push(t_f);
        d
    }

    /// The problem on the machine without joint limits, rate limits out of the way, with
    /// `f_max` halfway between the 4 s path's largest node force and its peak between two
    /// nodes (so only a check between the nodes sees it), no node margin, a small
    /// refinement, and `extra` resolution keys.
    fn problem(extra: &str) -> Problem {
        let rates = r#""ldot_max": 100.0, "lddot_max": 100.0"#;
        let probe = problem_on(
            "chapter-no-spin.json",
            &format!(r#", "limits": {{"f_max": 1e5, {rates}}}"#),
        );
        let (node, dense) = force_peaks(&probe, &path(4.0));
        assert!(dense > node + 1.0, "construction: {dense} N vs {node} N");
        problem_on(
            "chapter-no-spin.json",
            &format!(
                r#", "limits": {{"f_max": {}, {rates}}},
                   "resolution": {{"node_margin": 0.0{extra}}}, "refine": {{"evaluations": 300}}"#,
                0.5 * (node + dense)
            ),
        )
    }

    #[test]
    fn the_points_split_every_simpson_interval_evenly_and_keep_the_problems_own() {
        let p = problem(r#", "refine_subdivision": 4"#);
        let n = p.n_segments() * p.task().resolution.simpson_intervals; // 5 × 8
        let pts = subdivision_points(&p);
        assert_eq!(pts.len(), 3 * n);
        for (k, s) in pts.iter().enumerate() {
            // Interval j = k / 3, quarter q = k % 3 + 1: s = (4j + q) / 4n exactly
            // (both are the same division of small integers).
            let expected = (4 * (k / 3) + k % 3 + 1) as f64 / (4 * n) as f64;
            assert_eq!(*s, expected, "point {k}");
        }
        // A problem that already carries points (a global restart) keeps them.
        let with = p.with_constraint_points(vec![0.123], 0.0);
        let pts = subdivision_points(&with);
        assert_eq!(pts.len(), 3 * n + 1);
        assert!(pts.contains(&0.123));
        assert!(pts.windows(2).all(|w| w[0] < w[1]), "sorted, no duplicates");
        // Subdivision 1 adds nothing.
        let off = problem(r#", "refine_subdivision": 1"#);
        assert!(subdivision_points(&off).is_empty());
    }

    #[test]
    fn a_point_breaking_a_limit_between_the_nodes_is_refined_on_the_subdivided_problem() {
        let p = problem(r#", "refine_subdivision": 4"#);
        let fast = path(4.0);
        // Construction: the nodes see nothing, the dense check sees the force peak.
        assert!(p.evaluate(&fast).violations.is_clean());
        assert!(!dense_feasible(&p, &fast));
        let points = subdivision_points(&p);
        let subdivided = p.with_constraint_points(points.clone(), p.point_margin());
        assert!(
            !subdivided.evaluate(&fast).violations.is_clean(),
            "the points between the nodes see the peak"
        );
        let ((x, report, _), summary) = refine_subdivided(&p, std::slice::from_ref(&fast), &fast)
            .unwrap()
            .expect("the refined point fails the dense check: the second run applies");
        assert_eq!(summary.points, points.len());
        assert_eq!(summary.cost_after, report.cost_after);
        assert_eq!(summary.cost_after, subdivided.evaluate(&x).pseudo_cost);
        assert!(summary.evaluations > 1 && summary.evaluations <= 300);
        // Its result is clean at the nodes and at every point between them, and so passes
        // the dense check here (the peak was the only violation).
        assert!(subdivided.evaluate(&x).violations.is_clean());
        assert!(summary.feasible && dense_feasible(&p, &x));

        // Not run: subdivision 1, a refined point that passes the dense check, or the
        // refinement off.
        let off = problem(r#", "refine_subdivision": 1"#);
        assert!(
            refine_subdivided(&off, std::slice::from_ref(&fast), &fast)
                .unwrap()
                .is_none()
        );
        let slow = path(30.0);
        assert!(
            dense_feasible(&p, &slow),
            "construction: the slow path is feasible"
        );
        assert!(
            refine_subdivided(&p, std::slice::from_ref(&slow), &slow)
                .unwrap()
                .is_none()
        );
        let mut task = p.task().clone();
        task.refine = RefineSpec::Off;
        let no_refine = Problem::new(task, p.robot().clone()).unwrap();
        assert!(
            refine_subdivided(&no_refine, std::slice::from_ref(&fast), &fast)
                .unwrap()
                .is_none()
        );
    }
}
