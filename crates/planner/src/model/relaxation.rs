//! How far a path that has no timing is from one: the smallest factor on its force limits
//! with which the time-optimal timing exists.
//!
//! The penalty of such a path was graded by its largest static force over `f_max`. On
//! `time-optimal` that grades the wrong way: the best paths pass poses that need 100 kN
//! and more to hold still (a timing passes them at speed), so the static excess grows
//! towards them, and a search coming from outside their class is pushed away
//! (docs/log/planner.md, "Continuation from a relaxed force limit"). The factor that makes a
//! timing exist falls to 1 at the class's edge.

use crate::base::path_point;

/// Largest factor tried on the force limits; a path that is not timeable with it is priced
/// by it and its static excess.
pub(crate) const MAX_FORCE_FACTOR: f64 = 1e3;

/// Smallest excess `k − 1` resolved: a path timeable with `1 + MIN_EXCESS` is priced as
/// needing that much.
const MIN_EXCESS: f64 = 1e-3;

/// Bisection steps on `ln(k − 1)` in `[ln MIN_EXCESS, ln(MAX_FORCE_FACTOR − 1)]`: `k − 1`
/// is known to within a factor `(999 / 1e-3)^(1/2^STEPS)`, 5.5 % at 8 steps.
const STEPS: usize = 8;

/// `tp` with every force limit multiplied by `factor`.
fn relaxed(tp: &topp::Problem, factor: f64) -> Option<topp::Problem> {
    let n = tp.grid().len();
    let mut cons = Vec::with_capacity(n * tp.per_point());
    for i in 0..n {
        cons.extend(tp.constraints(i).iter().enumerate().map(|(k, c)| {
            if path_point::is_force_constraint(k) {
                topp::Constraint {
                    lo: c.lo * factor,
                    hi: c.hi * factor,
                    ..*c
                }
            } else {
                *c
            }
        }));
    }
    let x_max = (0..n).map(|i| tp.x_max(i)).collect();
    topp::Problem::new(tp.grid().to_vec(), cons, x_max).ok()
}

/// The smallest factor `k ∈ (1, MAX_FORCE_FACTOR]` on the force limits of `tp` (which has
/// no timing) with which a timing exists, `k − 1` rounded up to the bisection's
/// resolution (and to at least `MIN_EXCESS`); `None` when there is none up to
/// `MAX_FORCE_FACTOR`. Every step is one solve of the relaxed problem.
pub(crate) fn timeable_force_factor(tp: &topp::Problem) -> Option<f64> {
    let mut solver = topp::Solver::default();
    let mut timeable = |k: f64| {
        relaxed(tp, k).is_some_and(|p| solver.solve(&p, &topp::Options::default()).is_ok())
    };
    if !timeable(MAX_FORCE_FACTOR) {
        return None;
    }
    let (mut lo, mut hi) = (MIN_EXCESS.ln(), (MAX_FORCE_FACTOR - 1.0).ln());
    for _ in 0..STEPS {
        let mid = 0.5 * (lo + hi);
        if timeable(1.0 + mid.exp()) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(1.0 + hi.exp())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::penalty::SIGN_FLIP_NODE_PENALTY;
    use crate::model::problem::timed::tests::problem;
    use crate::model::problem::timed::tests::time_plan_path;

    /// Three grid points (the path at rest at both ends) with one force constraint each,
    /// `|s̈ + c| ≤ 1` in slot 6 of a 12-slot block (the others `|0| ≤ 1`). A factor `k`
    /// allows `s̈ ∈ [−k − c, k − c]`, so the path can leave rest exactly when `k > c`.
    fn static_problem(c: f64) -> topp::Problem {
        let free = topp::Constraint {
            a: 0.0,
            b: 0.0,
            c: 0.0,
            lo: -1.0,
            hi: 1.0,
        };
        let mut cons = Vec::new();
        for _ in 0..3 {
            let mut block = [free; 12];
            block[6] = topp::Constraint {
                a: 1.0,
                b: 0.0,
                c,
                lo: -1.0,
                hi: 1.0,
            };
            cons.extend(block);
        }
        topp::Problem::new(vec![0.0, 0.5, 1.0], cons, vec![1.0; 3]).unwrap()
    }

    #[test]
    fn the_factor_is_the_static_force_over_its_limit_to_the_bisection_s_resolution() {
        // One bisection step, as a factor on `k − 1`.
        let resolution = ((MAX_FORCE_FACTOR - 1.0) / MIN_EXCESS).powf(0.5f64.powi(STEPS as i32));
        for c in [1.01, 1.5, 2.0, 40.0, 900.0] {
            let tp = static_problem(c);
            assert!(topp::solve(&tp, &topp::Options::default()).is_err());
            let k = timeable_force_factor(&tp).unwrap();
            // Rounded up: at or above the exact factor c, by at most one bisection step
            // of `k − 1` (1e-12: the rounding of exp and ln).
            let want = c - 1.0;
            assert!(
                k - 1.0 >= want && k - 1.0 <= want * resolution * (1.0 + 1e-12),
                "c {c}: k {k}"
            );
            assert!(
                relaxed(&tp, k).is_some_and(|p| topp::solve(&p, &topp::Options::default()).is_ok())
            );
        }
        // Beyond the largest factor: none.
        assert_eq!(
            timeable_force_factor(&static_problem(2.0 * MAX_FORCE_FACTOR)),
            None
        );
    }

    #[test]
    fn only_the_force_slots_are_relaxed() {
        // The slots relaxed are the ones the timing's errors name as force limits.
        for k in 0..crate::base::path_point::CONSTRAINTS_PER_POINT
            + crate::base::path_point::TOLERANCE_CONSTRAINTS
        {
            let named = crate::base::path_point::constraint_name(k).starts_with("f_max");
            assert_eq!(
                crate::base::path_point::is_force_constraint(k),
                named,
                "slot {k}"
            );
        }
        let tp = static_problem(2.0);
        let r = relaxed(&tp, 3.0).unwrap();
        for i in 0..3 {
            for (k, (a, b)) in tp.constraints(i).iter().zip(r.constraints(i)).enumerate() {
                let f = if (6..12).contains(&k) { 3.0 } else { 1.0 };
                assert_eq!(
                    (b.lo, b.hi, b.a, b.b, b.c),
                    (a.lo * f, a.hi * f, a.a, a.b, a.c),
                    "slot {k}"
                );
            }
        }
    }

    #[test]
    fn a_path_with_no_timing_is_priced_by_the_force_factor_that_would_time_it() {
        let task = |f_max: f64| {
            problem(&format!(
                r#", "cost": "time", "timing": "time-optimal",
                   "limits": {{"l_min": 0.2, "l_max": 3.0, "ldot_max": 0.8, "lddot_max": 1.0, "f_max": {f_max}}}"#
            ))
        };
        let x = time_plan_path(5.0);
        // With the chapter's 2500 N the fixture path is timeable and clean, so nothing but
        // the missing timing is priced below.
        assert!(task(2500.0).evaluate(&x).violations.is_clean());
        let mut last = f64::INFINITY;
        // The start and the goal are held at rest with 1503 N at most (the task's own check
        // refuses less), and the path needs about 2390 N: limits between have no timing.
        for f_max in [1600.0, 1900.0, 2200.0] {
            let p = task(f_max);
            let e = p.evaluate(&x);
            assert_eq!(e.violations.f_max, 1, "f_max {f_max}: {:?}", e.violations);
            assert_eq!(e.cost, 30.0, "a path with no timing costs the time bound");
            // The evaluation's own grid: 150 equal intervals at the node margin.
            let path = crate::model::problem::path::path_of(&p, &x);
            let (grid, points) =
                crate::model::problem::path::uniform_points(&p, &path, 150).unwrap();
            let m = p.task().resolution.node_margin;
            let tp = crate::model::problem::path::timing_problem(&p, &grid, &points, m).unwrap();
            assert!(topp::solve(&tp, &topp::Options::default()).is_err());
            let k = timeable_force_factor(&tp).unwrap();
            assert!(k > 1.0);
            let w = p.task().penalty.weights[4];
            let want = SIGN_FLIP_NODE_PENALTY + w * (k - 1.0) * f_max / (0.01 * f_max);
            // The same operations in another order: a few ulps of 1e8.
            assert!(
                (e.penalty - want).abs() <= 1e-12 * want,
                "f_max {f_max}: {} vs {want}",
                e.penalty
            );
            // A looser limit is closer to a timing, and is priced lower.
            assert!(
                e.penalty < last,
                "f_max {f_max}: {} not below {last}",
                e.penalty
            );
            last = e.penalty;
        }
    }
}
