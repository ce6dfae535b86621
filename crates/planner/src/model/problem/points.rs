//! Continuous feasibility: constraint points between the integration nodes, and a
//! singularity test that a sign change of `det(Jacob)` between samples cannot slip
//! through.
//!
//! - A [`Problem`] may carry *constraint points*: instants (as fractions `s = t/t_f` of the
//!   travel time, so they move with a free `t_f`) at which every limit is checked with
//!   the same penalties as at the Simpson nodes, tightened by `resolution.point_margin`
//!   instead of `node_margin`. They are not integration nodes: the cost is unchanged.
//!   [`point_penalty`] is what [`Problem::evaluate`] adds for them.
//! - [`violating_instants_with`](crate::check::instants::violating_instants_with): from a dense check, the instants of the worst violations
//!   (local maxima per limit and leg), which the rounds of [`crate::search::rounds`] add as
//!   constraint points.
//! - [`refine_det`]: `det(Jacob)` along the path on `check_samples` points, each local
//!   minimum of `sign·det` refined by golden-section search between its neighbours, so
//!   a dip to zero (or a crossing and return) between two samples is found.

use rayon::prelude::*;
use spline::RestToRestSpline;

use crate::base::extreme;
use crate::base::penalty::LegExtremes;
use crate::base::penalty::SIGN_FLIP_NODE_PENALTY;
use crate::base::penalty::SINGULAR_NODE_PENALTY;
use crate::base::penalty::ViolationCounts;
use crate::base::penalty::penalty;
use crate::model::machine::NodeTracker;
use crate::model::problem::Problem;
use crate::model::problem::shortest_time::UnitNode;
use task::LengthMeasure;
use task::Task;

/// Golden-section iterations per local minimum of `sign·det`: the bracket (two sample
/// intervals) shrinks by `0.618^40 ≈ 4e-9` of itself, far below any feature of a spline
/// path sampled 20,001 times.
const GOLDEN_ITERATIONS: usize = 40;

/// Which limits [`point_penalty`] prices at the constraint points.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum PointLimits {
    /// Every limit, on the spline's own (uniform) clock.
    All,
    /// Only those that depend on the path and not on its timing: lengths, `det(Jacob)`,
    /// joint angles and leg interference (the time-optimal option prices the rest by
    /// adding the points to its timing grid).
    Geometric,
}

/// The penalty of the problem's constraint points for the path `spline`, with their
/// violations counted into `v` (the same counters as the nodes').
pub(crate) fn point_penalty(
    problem: &Problem,
    spline: &RestToRestSpline,
    which: PointLimits,
    v: &mut ViolationCounts,
) -> f64 {
    point_penalty_with(problem, spline, which, v, None)
}

/// [`point_penalty`], the points' inverse dynamics taken from `unit` (the closed-form
/// time's samples of the same shape at `t_f = 1`, one per point, scaled to the spline's
/// `t_f`; `model/problem/shortest_time.rs`) when given, instead of computed.
pub(crate) fn point_penalty_with(
    problem: &Problem,
    spline: &RestToRestSpline,
    which: PointLimits,
    v: &mut ViolationCounts,
    unit: Option<&[Option<UnitNode>]>,
) -> f64 {
    let geometric = which == PointLimits::Geometric;
    let points = problem.constraint_points();
    if points.is_empty() {
        return 0.0;
    }
    let task: &Task = problem.task();
    let lim = task.limits;
    let m = problem.point_margin();
    let tight = problem.tightened_limits(m);
    let w = task.penalty.weights;
    let style = task.penalty.style;
    let robot = problem.robot();
    let dim = problem.dim();
    let (mut p, mut pv, mut pa) = (vec![0.0; dim], vec![0.0; dim], vec![0.0; dim]);
    let mut machine = NodeTracker::new(robot, points.len());
    let mut kin = dynamics::Kinematics::default();
    let mut total = 0.0;
    for (j, &s) in points.iter().enumerate() {
        let t = (spline.t0() + s * spline.duration()).clamp(spline.t0(), spline.tf());
        spline.position(t, &mut p).expect("t in range");
        spline.velocity(t, &mut pv).expect("t in range");
        spline.acceleration(t, &mut pa).expect("t in range");
        let (x, xd, xdd) = problem.task_state(&p, &pv, &pa);
        let id = match unit {
            None => robot.inverse_dynamics(&x, &xd, &xdd).ok(),
            Some(u) => u[j].as_ref().map(|n| n.at(spline.duration(), &mut kin)),
        };
        let Some(id) = id else {
            v.singular_nodes += 1;
            total += SINGULAR_NODE_PENALTY;
            continue;
        };
        // Below the dense check's near-zero threshold, not only of the other sign: the
        // rounds add the instant of the smallest `det` the check found, where a path that
        // touches the singularity surface (or crosses it and back between two samples)
        // may still have the start's sign.
        if id.det_jacobian * problem.det_sign() < problem.near_zero_det() {
            v.det_sign_flips += 1;
            total += SIGN_FLIP_NODE_PENALTY;
        }
        if let Some(mt) = &mut machine {
            mt.observe(robot, j, &x);
        }
        for i in 0..6 {
            let off = match lim.length_applies_to {
                LengthMeasure::Leg => 0.0,
                LengthMeasure::Stroke => robot.legs()[i].upper_length,
            };
            let l = id.lengths[i] - off;
            if geometric {
                // Zero rate, acceleration and force are within every limit: lengths only.
                LegExtremes::of(l, 0.0, 0.0, 0.0).add_penalties(task, tight, &mut total, v);
                continue;
            }
            LegExtremes::of(l, id.rates[i], id.accelerations[i], id.forces[i])
                .add_penalties(task, tight, &mut total, v);
            if let Some(acts) = robot.actuators() {
                // The force-speed envelope, priced as at the nodes (model/actuation.rs): force
                // weight, relative to the stall force.
                let a = &acts[i];
                let (f, r) = (id.forces[i], id.rates[i]);
                let ex = a.motor_force(f, r).abs() - a.max_force(r) * (1.0 - m);
                total += penalty(style, w[4], ex, a.max_force(0.0), &mut v.envelope);
            }
        }
    }
    if let Some(mt) = &machine {
        total += mt.penalty(robot, style, m, v);
    }
    total
}

/// `points` with `new` instants added: sorted, without duplicates. The one rule by which
/// the constraint-point rounds, the polish passes and the subdivided refinement grow a
/// problem's constraint points.
pub(crate) fn merge_points(points: &[f64], new: impl IntoIterator<Item = f64>) -> Vec<f64> {
    let mut merged = points.to_vec();
    merged.extend(new);
    merged.sort_by(f64::total_cmp);
    merged.dedup();
    merged
}

/// `check.det_refined` of `summary.json`: the continuous singularity test.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct DetRefined {
    /// The smallest `sign(det_start)·det(Jacob)` found (negative = the path crossed).
    pub min_signed_det: f64,
    /// Its instant on the uniform clock `t = s·t_f`, s.
    pub t: f64,
    /// The threshold: [`crate::base::extreme::NEAR_ZERO_DET_FRACTION`] of the smaller end value.
    pub threshold: f64,
    /// Local minima refined.
    pub minima_refined: usize,
    /// `min_signed_det ≥ threshold`.
    pub ok: bool,
}

/// The continuous singularity test of a decision's path: `sign·det(Jacob)` on `n`
/// uniform instants (kinematics only: `det` depends on the pose alone, so the result
/// holds for any timing of the path), each local minimum refined by golden-section search
/// over its two neighbouring intervals. Poses where the kinematics fail count as
/// `det = 0`.
pub fn refine_det(problem: &Problem, decision: &[f64], n: usize) -> DetRefined {
    let spline = problem.spline(decision);
    let dim = problem.dim();
    let mut p = vec![0.0; dim];
    let g = |t: f64| det_signed_at(problem, &spline, t, &mut p);
    let (t0, tf) = (spline.t0(), spline.tf());
    let n = n.max(3);
    let ts: Vec<f64> = (0..n)
        .map(|k| t0 + (tf - t0) * k as f64 / (n - 1) as f64)
        .collect();
    // The samples in parallel (each a function of its instant only, collected in order:
    // the same values for any thread count); the few golden-section searches below run
    // sequentially.
    let vals: Vec<f64> = ts
        .par_iter()
        .map_init(
            || vec![0.0; dim],
            |p, &t| det_signed_at(problem, &spline, t, p),
        )
        .collect();
    let threshold = extreme::near_zero_det_threshold(vals[0], vals[n - 1]);
    let (best, best_t, minima) = refine_minima(&ts, &vals, g, GOLDEN_ITERATIONS);
    DetRefined {
        min_signed_det: best,
        t: best_t,
        threshold,
        minima_refined: minima,
        ok: best >= threshold,
    }
}

/// The smallest value of `g` found from its samples `vals` at the increasing instants
/// `ts`: each local minimum of the samples refined by golden-section search over its two
/// neighbouring intervals (`iterations` steps, each one call of `g`). Returns that value,
/// its instant and the number of local minima refined.
pub(crate) fn refine_minima(
    ts: &[f64],
    vals: &[f64],
    mut g: impl FnMut(f64) -> f64,
    iterations: usize,
) -> (f64, f64, usize) {
    let n = vals.len();
    let (mut best, mut best_t) = (f64::INFINITY, ts.first().copied().unwrap_or(0.0));
    let mut minima = 0;
    for k in 0..n {
        let is_min = (k == 0 || vals[k] <= vals[k - 1]) && (k + 1 == n || vals[k] <= vals[k + 1]);
        if vals[k] < best {
            best = vals[k];
            best_t = ts[k];
        }
        if !is_min {
            continue;
        }
        minima += 1;
        let (mut a, mut b) = (ts[k.saturating_sub(1)], ts[(k + 1).min(n - 1)]);
        let r = 0.5 * (5f64.sqrt() - 1.0);
        let mut c = b - r * (b - a);
        let mut d = a + r * (b - a);
        let (mut gc, mut gd) = (g(c), g(d));
        for _ in 0..iterations {
            if gc < gd {
                b = d;
                d = c;
                gd = gc;
                c = b - r * (b - a);
                gc = g(c);
            } else {
                a = c;
                c = d;
                gc = gd;
                d = a + r * (b - a);
                gd = g(d);
            }
        }
        for (t, v) in [(c, gc), (d, gd)] {
            if v < best {
                best = v;
                best_t = t;
            }
        }
    }
    (best, best_t, minima)
}

/// `sign·det(Jacob)` (the start's sign) at the pose of `spline` at its parameter `u` (a
/// time, or the path parameter `s` of a spline on `[0, 1]`), `p` the position buffer; 0
/// where the kinematics fail.
pub(crate) fn det_signed_at(
    problem: &Problem,
    spline: &RestToRestSpline,
    u: f64,
    p: &mut [f64],
) -> f64 {
    spline.position(u, p).expect("u in the spline's range");
    // On the stack: this runs inside the evaluation's golden-section search.
    let zeros = [0.0; 6];
    let zero = &zeros[..problem.dim()];
    let (x, _, _) = problem.task_state(p, zero, zero);
    problem
        .robot()
        .kinematics(&x)
        .map_or(0.0, |k| problem.det_sign() * k.det())
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::check::instants::dense_check;
    use crate::check::instants::violating_instants;

    pub(crate) fn problem_on(robot_file: &str, extra: &str) -> Problem {
        let robot = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../data/robots")
            .join(robot_file);
        let text = format!(
            r#"{{"robot": "{}", "start": [1.6, 0.2, 0.6, 0, 0, 0], "goal": [0.8, 0.1, 0.4, 0, 0, 0],
                "time": {{"free": {{"min": 1.0, "max": 30.0}}}}{extra}}}"#,
            robot.display()
        );
        let task: Task = Task::parse(&text).unwrap();
        let robot = dynamics::Robot::from_file(&task.robot).unwrap();
        Problem::new(task, robot).unwrap()
    }

    fn problem(extra: &str) -> Problem {
        problem_on("chapter.json", extra)
    }

    /// Largest `|f_i|` over the Simpson nodes and over a dense sampling of the path.
    pub(crate) fn force_peaks(p: &Problem, d: &[f64]) -> (f64, f64) {
        let spline = p.spline(d);
        let m = p.task().resolution.simpson_intervals;
        let nodes = p.n_segments() * m;
        let at = |t: f64| {
            let dim = p.dim();
            let (mut a, mut b, mut c) = (vec![0.0; dim], vec![0.0; dim], vec![0.0; dim]);
            spline.position(t, &mut a).unwrap();
            spline.velocity(t, &mut b).unwrap();
            spline.acceleration(t, &mut c).unwrap();
            let (x, xd, xdd) = p.task_state(&a, &b, &c);
            let id = p.robot().inverse_dynamics(&x, &xd, &xdd).unwrap();
            id.forces.iter().fold(0.0f64, |m, f| m.max(f.abs()))
        };
        let tf = spline.tf();
        let node = (0..=nodes)
            .map(|k| at(tf * k as f64 / nodes as f64))
            .fold(0.0, f64::max);
        let dense = (0..=20_000)
            .map(|k| at(tf * k as f64 / 20_000.0))
            .fold(0.0, f64::max);
        (node, dense)
    }

    /// The shipped `time` plan's path (seed 1; singularity-free) at travel time `t_f`.
    pub(crate) const TIME_PLAN: [f64; 6] = [
        0.9981470646960399,
        0.7949785912251642,
        0.3583821123972552,
        0.47849020509944823,
        0.7134076507720981,
        0.47426981873543017,
    ];

    /// [`TIME_PLAN`]'s path on a varied-orientation task (`t_f` 20 s) with both free
    /// points twisted by `amp` rad in ψ: past some twist the platform crosses the
    /// singularity surface.
    pub(crate) fn twist(amp: f64) -> Vec<f64> {
        let t = &TIME_PLAN;
        vec![
            t[0], t[1], t[2], amp, 0.0, 0.0, t[3], t[4], t[5], amp, 0.0, 0.0, 20.0,
        ]
    }

    /// The twist amplitudes `(lo, hi)` that bracket where `reached` starts to hold, after
    /// `steps` bisections of `[0, 3]` rad (the construction asserts that 3 rad reaches it
    /// and 0 does not).
    pub(crate) fn bisect_twist(reached: impl Fn(f64) -> bool, steps: usize) -> (f64, f64) {
        let (mut lo, mut hi) = (0.0, 3.0);
        assert!(
            reached(hi) && !reached(lo),
            "construction: a twist of 3 rad must reach it, and no twist must not"
        );
        for _ in 0..steps {
            let mid = 0.5 * (lo + hi);
            if reached(mid) { hi = mid } else { lo = mid }
        }
        (lo, hi)
    }

    #[test]
    fn a_limit_broken_only_between_nodes_is_caught_and_then_seen_by_the_added_points() {
        // A fast (4 s) run of a real plan's path: its force peaks between two nodes.
        // The machine without joint limits, and rate limits out of the way: only f_max.
        let rates = r#""ldot_max": 100.0, "lddot_max": 100.0"#;
        let base = problem_on(
            "chapter-no-spin.json",
            &format!(r#", "limits": {{"f_max": 1e5, {rates}}}"#),
        );
        let mut d = TIME_PLAN.to_vec();
        d.push(4.0);
        let (node, dense) = force_peaks(&base, &d);
        assert!(
            dense > node + 1.0,
            "construction: peak {dense} N vs nodes {node} N"
        );
        // f_max between the two peaks, no node margin: the nodes see no violation.
        let f_max = 0.5 * (node + dense);
        let p = problem_on(
            "chapter-no-spin.json",
            &format!(
                r#", "limits": {{"f_max": {f_max}, {rates}}}, "resolution": {{"node_margin": 0.0}}"#
            ),
        );
        let e = p.evaluate(&d);
        assert!(e.violations.is_clean(), "{:?}", e.violations);
        // The dense check catches it.
        let (rows, check) = dense_check(&p, &d);
        assert!(!check.feasible);
        assert!(
            check.violations.iter().any(|v| v.starts_with("f_max")),
            "{:?}",
            check.violations
        );
        // The round machinery: the instants it adds make the evaluation see it.
        let tf = p.travel_time(&d);
        let points = violating_instants(&p, &rows, &check, tf);
        assert!(!points.is_empty());
        let with = p.with_constraint_points(points, 0.0);
        let e = with.evaluate(&d);
        assert!(
            e.violations.f_max > 0 && e.penalty > 0.0,
            "{:?}",
            e.violations
        );
        assert_eq!(
            e.cost,
            p.evaluate(&d).cost,
            "points are not integration nodes"
        );
    }

    #[test]
    fn a_path_crossing_det_zero_between_samples_is_refused() {
        // A varied-orientation path that twists (ψ) out and back: past some twist the
        // platform crosses the singularity surface. Bisect the excursion so the path
        // just crosses and returns (a short stretch with the other sign).
        let p = problem(r#", "orientation": "varied""#);
        let crosses = |amp: f64| refine_det(&p, &twist(amp), 20_001).min_signed_det < 0.0;
        let (_, hi) = bisect_twist(crosses, 30);
        let d = twist(hi);
        // Between the 41 samples of a coarse check the crossing is invisible...
        let (rows, failed) = crate::check::dense::sample(&p, &d, 41);
        let coarse = crate::check::dense::check(&p, &rows, failed);
        assert_eq!(
            coarse.det_sign_changes, 0,
            "construction: the samples must miss it"
        );
        // ...but the refinement of the local minima finds it with the same 41 samples.
        let r = refine_det(&p, &d, 41);
        assert!(!r.ok && r.min_signed_det < 0.0, "{r:?}");
        // The plan's dense check refuses the path, and the added point sees the flip.
        let (rows, check) = dense_check(&p, &d);
        assert!(!check.feasible, "{:?}", check.violations);
        let points = violating_instants(&p, &rows, &check, p.travel_time(&d));
        let e = p.with_constraint_points(points, 0.0).evaluate(&d);
        assert!(e.violations.det_sign_flips > 0, "{:?}", e.violations);
    }

    /// A path that touches the singularity surface without crossing it: `det` keeps the
    /// start's sign but falls below the dense check's near-zero threshold. The dense check
    /// refuses it, and the constraint point the rounds add at that instant prices it
    /// (before, a point priced only the other sign, so the rounds could not repair it).
    #[test]
    fn a_constraint_point_where_det_touches_zero_is_priced() {
        let p = problem(r#", "orientation": "varied""#);
        let lowest = |amp: f64| refine_det(&p, &twist(amp), 20_001);
        // Half the threshold: close enough to count as touching, far enough from 0 for
        // the inverse dynamics at the point to succeed (at `det` ≈ 0 they fail, and a
        // failed point was priced before too).
        let below_half = |amp: f64| {
            let r = lowest(amp);
            r.min_signed_det < 0.5 * r.threshold
        };
        assert!(lowest(0.0).ok, "construction: no twist keeps clear");
        let (_, hi) = bisect_twist(below_half, 40);
        let d = twist(hi);
        let r = lowest(hi);
        assert!(
            r.min_signed_det > 0.0 && !r.ok,
            "construction: touching, not crossing: {r:?}"
        );
        let (rows, check) = dense_check(&p, &d);
        assert!(!check.feasible, "{:?}", check.violations);
        let points = violating_instants(&p, &rows, &check, p.travel_time(&d));
        let spline = p.spline(&d);
        let at = (r.t - spline.t0()) / spline.duration();
        assert!(
            points.iter().any(|&s| (s - at).abs() < 1e-12),
            "the instant of the smallest det is a point: {points:?} vs {at}"
        );
        let e = p.with_constraint_points(vec![at], 0.0).evaluate(&d);
        assert!(e.violations.det_sign_flips > 0, "{:?}", e.violations);
        // Away from the touching instant a point sees nothing.
        let e = p.with_constraint_points(vec![0.02], 0.0).evaluate(&d);
        assert_eq!(e.violations.det_sign_flips, 0, "{:?}", e.violations);
    }
}
