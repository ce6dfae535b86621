//! The instants of a dense check's worst violations, which the constraint-point rounds
//! add as constraint points ([`violating_instants_with`]), and the dense check of a
//! decision with the continuous singularity test ([`dense_check`]).

use crate::base::trajectory::EvaluatedRow;
use crate::check::dense::DenseCheck;
use crate::check::dense::check;
use crate::check::dense::sample;
use crate::check::instants;
use crate::model::machine;
use crate::model::problem::Problem;
use crate::model::problem::points::PointLimits;
use crate::model::problem::points::refine_det;
use task::LengthMeasure;

/// At most this many instants per (limit, leg) from one dense check: the worst local
/// maxima; later rounds add more if they are still needed.
const INSTANTS_PER_LIMIT_AND_LEG: usize = 3;

/// Local maxima (in sample order) of `values` that are positive, worst first, at most
/// `keep`: indices into `values`.
fn positive_local_maxima(values: &[f64], keep: usize) -> Vec<usize> {
    let n = values.len();
    let mut found: Vec<usize> = (0..n)
        .filter(|&k| {
            values[k] > 0.0
                && (k == 0 || values[k] >= values[k - 1])
                && (k + 1 == n || values[k] > values[k + 1])
        })
        .collect();
    found.sort_by(|&a, &b| values[b].total_cmp(&values[a]).then(a.cmp(&b)));
    found.truncate(keep);
    found
}

/// The instants (fractions `s = t/t_f` of the travel time, sorted, deduplicated) of the
/// worst violations of a dense check of the uniform-clock path: per limit of Eqs. 22–25
/// and leg, up to [`INSTANTS_PER_LIMIT_AND_LEG`] local maxima of the violation; the worst
/// instant of each violated joint-angle kind and of leg interference; and the refined
/// minimum of `sign·det` when it is too small.
#[cfg(test)]
pub(crate) fn violating_instants(
    problem: &Problem,
    rows: &[EvaluatedRow],
    check: &DenseCheck,
    tf: f64,
) -> Vec<f64> {
    let to_s = |t: f64| if tf > 0.0 { t / tf } else { 0.0 };
    violating_instants_with(problem, rows, check, PointLimits::All, to_s)
}

/// `violating_instants` (the tests' shape) for rows on any clock: `to_s` maps a row's time to the path
/// parameter `s` (the time-optimal option's rows are not on `t = s·t_f`). With
/// [`PointLimits::Geometric`] only the limits that do not depend on the timing give
/// instants: a time-optimal timing runs along its rate, acceleration and force limits by
/// design (each one near-violated everywhere), and the final re-timing's interval
/// refinement keeps those, not the points.
pub(crate) fn violating_instants_with(
    problem: &Problem,
    rows: &[EvaluatedRow],
    check: &DenseCheck,
    which: PointLimits,
    to_s: impl Fn(f64) -> f64,
) -> Vec<f64> {
    let geometric = which == PointLimits::Geometric;
    let lim = problem.task().limits;
    let robot = problem.robot();
    let mut out = Vec::new();
    let ts: Vec<f64> = rows.iter().map(|r| r.row.t).collect();
    for i in 0..6 {
        let off = match lim.length_applies_to {
            LengthMeasure::Leg => 0.0,
            LengthMeasure::Stroke => robot.legs()[i].upper_length,
        };
        // Near-violations count too (limits tightened by the points' margin): the round
        // runs because something is violated, and a peak just inside the limit next to
        // it is the one the re-optimisation would push over.
        let m = problem.point_margin();
        let [l_min, l_max, ldot_max, lddot_max, f_max] = problem.tightened_limits(m);
        let series: [Vec<f64>; 5] = [
            rows.iter()
                .map(|r| l_min - (r.id.lengths[i] - off))
                .collect(),
            rows.iter().map(|r| r.id.lengths[i] - off - l_max).collect(),
            rows.iter()
                .map(|r| r.id.rates[i].abs() - ldot_max)
                .collect(),
            rows.iter()
                .map(|r| r.id.accelerations[i].abs() - lddot_max)
                .collect(),
            rows.iter().map(|r| r.id.forces[i].abs() - f_max).collect(),
        ];
        // Lengths only (the first two series) when the timing's limits are not wanted.
        for s in series.iter().take(if geometric { 2 } else { 5 }) {
            out.extend(
                positive_local_maxima(s, INSTANTS_PER_LIMIT_AND_LEG)
                    .into_iter()
                    .map(|k| ts[k]),
            );
        }
        // The actuator's force-speed envelope (robots with actuator data): a pointwise
        // limit like f_max, so its peaks become points too. The RMS (thermal) limit is an
        // integral over the whole motion and is priced at the Simpson nodes only.
        if let (Some(acts), false) = (robot.actuators(), geometric) {
            let a = &acts[i];
            let excess: Vec<f64> = rows
                .iter()
                .map(|r| {
                    let (f, v) = (r.id.forces[i], r.id.rates[i]);
                    a.motor_force(f, v).abs() - a.max_force(v) * (1.0 - m)
                })
                .collect();
            out.extend(
                positive_local_maxima(&excess, INSTANTS_PER_LIMIT_AND_LEG)
                    .into_iter()
                    .map(|k| ts[k]),
            );
        }
    }
    if let Some(j) = &check.joints {
        for w in [
            j.base_bend,
            j.base_angle_first,
            j.base_angle_second,
            j.platform_cone,
        ]
        .into_iter()
        .flatten()
        {
            if w.margin < 0.0 {
                out.push(w.t);
            }
        }
    }
    if check.interference.is_some_and(|w| w.value < 0.0) {
        // Per pair of legs, the local minima of the clearance that are under the points'
        // required clearance (as the machine's node rule: a multiple of the margin times
        // the two radii).
        let m = problem.point_margin();
        let clear: Vec<[Option<f64>; 15]> = rows
            .iter()
            .map(|r| {
                robot
                    .kinematics(&r.row.x)
                    .map_or([None; 15], |k| robot.leg_clearances(&k))
            })
            .collect();
        for (k, &(i, j)) in dynamics::LEG_PAIRS.iter().enumerate() {
            let radius = |l: usize| {
                let leg = &robot.legs()[l];
                leg.lower_radius
                    .unwrap_or(0.0)
                    .max(leg.upper_radius.unwrap_or(0.0))
            };
            let need = machine::INTERFERENCE_MARGIN_FACTOR * m * (radius(i) + radius(j));
            let series: Vec<f64> = clear
                .iter()
                .map(|c| c[k].map_or(f64::NEG_INFINITY, |c| need - c))
                .collect();
            out.extend(
                positive_local_maxima(&series, INSTANTS_PER_LIMIT_AND_LEG)
                    .into_iter()
                    .map(|q| ts[q]),
            );
        }
    }
    if let Some(d) = &check.det_refined {
        if !d.ok {
            out.push(d.t);
        }
    }
    // Each instant with its two neighbours half a node spacing away: a peak that the
    // re-optimisation moves a little is still pinned by a point.
    let half = 0.5 / (problem.n_segments() * problem.task().resolution.simpson_intervals) as f64;
    let mut s: Vec<f64> = out
        .into_iter()
        .map(|t| to_s(t).clamp(0.0, 1.0))
        .flat_map(|s| [s - half, s, s + half])
        .filter(|s| (0.0..=1.0).contains(s))
        .collect();
    s.sort_by(f64::total_cmp);
    s.dedup();
    s
}

/// Add the continuous singularity test to a dense check (a violation if it fails).
pub(crate) fn apply_det_refinement(problem: &Problem, decision: &[f64], check: &mut DenseCheck) {
    let d = refine_det(problem, decision, problem.task().resolution.check_samples);
    if !d.ok {
        check.violations.push(format!(
            "det(Jacob) (times the start's sign) falls to {:e} at t = {:.4} s between samples, below {:e}: \
             the path touches or crosses a singularity",
            d.min_signed_det, d.t, d.threshold
        ));
        check.feasible = false;
    }
    check.det_refined = Some(d);
}

/// Dense check of a decision on the uniform clock, with the continuous singularity test.
pub(crate) fn dense_check(problem: &Problem, decision: &[f64]) -> (Vec<EvaluatedRow>, DenseCheck) {
    let (rows, failed) = sample(problem, decision, problem.task().resolution.check_samples);
    let mut c = check(problem, &rows, failed);
    instants::apply_det_refinement(problem, decision, &mut c);
    (rows, c)
}
