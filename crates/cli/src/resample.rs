//! The samples of `stewart export`: a plan's own trajectory at the instants `k / rate`
//! (`k = 0, 1, …`) and at `t_f` itself, with the inverse dynamics of each (leg lengths,
//! rates, accelerations, forces).
//!
//! How a plan's timing is sampled, by what `summary.json` holds:
//! - **uniform clock** (no `timing`: `stewart plan` under the default timing, or a kept
//!   uniform-clock plan of `dominate_uniform`): exact. The path is the B-spline of the
//!   summary's control points over `[0, t_f]`, evaluated at each instant.
//! - **a re-timing** (`source_plan`: `stewart retime`'s output): exact. The summary holds
//!   the re-timing's options (grid, rate, margin, smooth window, jerk limit), the re-timing
//!   is deterministic, so it is run again and accepted only if it reproduces the plan's
//!   `trajectory.csv` bit for bit (the rows' SHA-256 equals the summary's record); then the
//!   reproduced timing `s(t)` is sampled.
//! - **otherwise** (a `stewart plan` under `"timing": "time-optimal"`, whose final timing
//!   comes out of the planner's own stages; or a re-timing that does not reproduce, e.g. of
//!   another version): the timing itself is not in the plan directory, only its rows are.
//!   Each instant is then interpolated between the two rows around it by the quintic
//!   Hermite polynomial of their `x`, `ẋ`, `ẍ` (exact at the rows; its error is
//!   `O(h⁶)` where `ẍ` is smooth, `h` the row spacing, and `O(h²·Δẍ)` across a jump `Δẍ`
//!   of the bang-bang timing), and the legs are the inverse dynamics of the interpolated
//!   state. The caller says so on standard error.

use anyhow::{Context, Result, bail, ensure};
use dynamics::nalgebra::Vector6;
use planner::retime::{PlanSummary, RetimeOptions, sample_uniform};
use planner::trajectory::{EvaluatedRow, TrajectoryRow, read_trajectory};
use planner::{PlanDir, Problem, TrajectoryDigest};

/// Most rows an export writes (10⁶: 1 kHz for 1000 s; about 0.7 GB of CSV at ~700
/// bytes a row, more as JSON).
pub(crate) const MAX_EXPORT_ROWS: f64 = 1e6;

/// How the samples were made.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Method {
    /// The uniform clock's spline, evaluated.
    UniformClock,
    /// The re-timing run again, reproducing the plan's rows bit for bit.
    ReproducedTiming,
    /// Quintic Hermite interpolation of the plan's rows (the timing is not in the plan).
    InterpolatedRows,
}

impl Method {
    /// The method as the export documents it.
    pub(crate) fn name(self) -> &'static str {
        match self {
            Method::UniformClock => "exact: uniform clock, spline evaluated",
            Method::ReproducedTiming => {
                "exact: re-timing reproduced bit for bit (checksum of trajectory.csv), timing sampled"
            }
            Method::InterpolatedRows => {
                "interpolated: quintic Hermite of trajectory.csv's rows (x, xdot, xddot)"
            }
        }
    }
}

/// The instants of an export at `rate_hz` over `[0, t_f]`: `k / rate` for
/// `k = 0 … ⌊t_f·rate⌋`, and `t_f` itself last (a last `k / rate` within 1 ns of `t_f` is
/// replaced by it), as `stewart retime` samples.
///
/// # Errors
/// A rate that is not finite and positive, or one that gives more than
/// [`MAX_EXPORT_ROWS`] rows.
pub(crate) fn instants(t_f: f64, rate_hz: f64) -> Result<Vec<f64>> {
    ensure!(
        rate_hz.is_finite() && rate_hz > 0.0,
        "--rate must be a positive, finite number of samples per second, got {rate_hz}"
    );
    ensure!(
        t_f.is_finite() && t_f > 0.0,
        "the plan's t_f = {t_f} is not positive"
    );
    let rows = (t_f * rate_hz).floor() + 2.0;
    ensure!(
        rows <= MAX_EXPORT_ROWS,
        "--rate {rate_hz} Hz over t_f = {t_f} s gives {rows:.3e} rows, more than the \
         {MAX_EXPORT_ROWS:.0e} an export writes: give a lower rate"
    );
    let n = (t_f * rate_hz).floor() as usize;
    let mut t: Vec<f64> = (0..=n).map(|k| k as f64 / rate_hz).collect();
    if t_f - t[n] > 1e-9 {
        t.push(t_f);
    } else {
        t[n] = t_f;
    }
    Ok(t)
}

/// The plan sampled at `rate_hz` (see the module docs), and how.
///
/// # Errors
/// A bad rate ([`instants`]), a plan whose `t_f` is not its path's, or a sample where
/// the inverse dynamics fail (a singular pose).
pub(crate) fn resample(
    problem: &Problem,
    dir: &PlanDir,
    plan: &PlanSummary,
    rate_hz: f64,
) -> Result<(Vec<EvaluatedRow>, Method)> {
    let times = instants(plan.t_f, rate_hz)?;
    let summary = &dir.summary;
    if summary.get("timing").is_none() {
        return Ok((uniform(problem, plan, &times)?, Method::UniformClock));
    }
    if summary.get("source_plan").is_some()
        && let Some(rows) = reproduced(problem, plan, summary, rate_hz)?
    {
        return Ok((rows, Method::ReproducedTiming));
    }
    let rows = read_trajectory(dir.csv.as_slice()).context("reading trajectory.csv's rows")?;
    Ok((
        interpolated(problem, &rows, &times)?,
        Method::InterpolatedRows,
    ))
}

fn evaluate(problem: &Problem, row: TrajectoryRow) -> Result<EvaluatedRow> {
    let id = problem
        .robot()
        .inverse_dynamics(&row.x, &row.xd, &row.xdd)
        .with_context(|| format!("at t = {} s", row.t))?;
    Ok(EvaluatedRow { row, id })
}

/// The uniform clock: the spline of the decision over `[0, t_f]`.
fn uniform(problem: &Problem, plan: &PlanSummary, times: &[f64]) -> Result<Vec<EvaluatedRow>> {
    let spline = problem.spline(&plan.decision);
    // The summary's t_f is the decision's own (equal, not just close: both are the number
    // the planner wrote), unless the task's fixed time is not the plan's.
    ensure!(
        spline.tf() == plan.t_f,
        "summary.json's t_f = {} s is not the task's travel time {} s: give the task the \
         plan was made with",
        plan.t_f,
        spline.tf()
    );
    let d = problem.dim();
    let (mut p, mut v, mut a) = (vec![0.0; d], vec![0.0; d], vec![0.0; d]);
    times
        .iter()
        .map(|&t| {
            spline.position(t, &mut p)?;
            spline.velocity(t, &mut v)?;
            spline.acceleration(t, &mut a)?;
            let (x, xd, xdd) = problem.task_state(&p, &v, &a);
            evaluate(problem, TrajectoryRow { t, x, xd, xdd })
        })
        .collect()
}

/// A number of the summary's `timing` section.
fn timing_number(summary: &serde_json::Value, pointer: &str) -> Option<f64> {
    summary.pointer(&format!("/timing{pointer}"))?.as_f64()
}

/// A `stewart retime` output's timing, run again from its options: the rows at `rate_hz`
/// if the re-run reproduces the plan's rows bit for bit, `None` otherwise.
fn reproduced(
    problem: &Problem,
    plan: &PlanSummary,
    summary: &serde_json::Value,
    rate_hz: f64,
) -> Result<Option<Vec<EvaluatedRow>>> {
    let (Some(grid), Some(rate), Some(margin)) = (
        timing_number(summary, "/grid"),
        timing_number(summary, "/rate_hz"),
        timing_number(summary, "/margin"),
    ) else {
        return Ok(None);
    };
    let options = RetimeOptions {
        grid: grid as usize,
        rate_hz: rate,
        margin,
        slowdown: 1.0,
        smooth: timing_number(summary, "/smooth/window"),
        jerk: timing_number(summary, "/jerk/limit"),
    };
    let Ok(retimed) = planner::retime::retime(problem, &plan.decision, &options) else {
        return Ok(None);
    };
    let Some(record) = summary.get("trajectory") else {
        return Ok(None);
    };
    let record: TrajectoryDigest = serde_json::from_value(record.clone())?;
    if TrajectoryDigest::of_rows(&retimed.rows) != record {
        return Ok(None);
    }
    let path = problem
        .spline(&plan.decision)
        .with_time(0.0, 1.0)
        .expect("[0, 1] is a valid time range");
    let (rows, failed) =
        sample_uniform(problem, &path, retimed.timing(), rate_hz, retimed.slowdown);
    if failed > 0 {
        bail!("the inverse dynamics fail at {failed} of the samples (a singular pose)");
    }
    // The re-run's last instant is the summary's t_f, which the record has checked.
    ensure!(
        rows.last().map(|r| r.row.t) == Some(plan.t_f),
        "the reproduced timing does not end at summary.json's t_f = {} s",
        plan.t_f
    );
    Ok(Some(rows))
}

/// The quintic Hermite polynomial of two rows at `t` (`t0 ≤ t ≤ t1`): position, rate and
/// acceleration, each matching both rows' `x`, `ẋ`, `ẍ` at their ends.
fn hermite(r0: &TrajectoryRow, r1: &TrajectoryRow, t: f64) -> TrajectoryRow {
    let h = r1.t - r0.t;
    let u = (t - r0.t) / h;
    let (u2, u3, u4, u5) = (u * u, u * u * u, u * u * u * u, u * u * u * u * u);
    // Basis of p0, h·v0, h²·a0, p1, h·v1, h²·a1: values, and d/du, d²/du².
    let b = [
        1.0 - 10.0 * u3 + 15.0 * u4 - 6.0 * u5,
        u - 6.0 * u3 + 8.0 * u4 - 3.0 * u5,
        0.5 * u2 - 1.5 * u3 + 1.5 * u4 - 0.5 * u5,
        10.0 * u3 - 15.0 * u4 + 6.0 * u5,
        -4.0 * u3 + 7.0 * u4 - 3.0 * u5,
        0.5 * u3 - u4 + 0.5 * u5,
    ];
    let d = [
        -30.0 * u2 + 60.0 * u3 - 30.0 * u4,
        1.0 - 18.0 * u2 + 32.0 * u3 - 15.0 * u4,
        u - 4.5 * u2 + 6.0 * u3 - 2.5 * u4,
        30.0 * u2 - 60.0 * u3 + 30.0 * u4,
        -12.0 * u2 + 28.0 * u3 - 15.0 * u4,
        1.5 * u2 - 4.0 * u3 + 2.5 * u4,
    ];
    let dd = [
        -60.0 * u + 180.0 * u2 - 120.0 * u3,
        -36.0 * u + 96.0 * u2 - 60.0 * u3,
        1.0 - 9.0 * u + 18.0 * u2 - 10.0 * u3,
        60.0 * u - 180.0 * u2 + 120.0 * u3,
        -24.0 * u + 84.0 * u2 - 60.0 * u3,
        3.0 * u - 12.0 * u2 + 10.0 * u3,
    ];
    let ends: [Vector6<f64>; 6] = [
        r0.x,
        r0.xd * h,
        r0.xdd * (h * h),
        r1.x,
        r1.xd * h,
        r1.xdd * (h * h),
    ];
    let mix = |w: &[f64; 6]| {
        w.iter()
            .zip(&ends)
            .fold(Vector6::zeros(), |acc, (w, e)| acc + e * *w)
    };
    TrajectoryRow {
        t,
        x: mix(&b),
        xd: mix(&d) / h,
        xdd: mix(&dd) / (h * h),
    }
}

/// The rows at `times`, interpolated (a time equal to a row's is that row).
fn interpolated(
    problem: &Problem,
    rows: &[TrajectoryRow],
    times: &[f64],
) -> Result<Vec<EvaluatedRow>> {
    ensure!(
        rows.windows(2).all(|w| w[1].t > w[0].t),
        "trajectory.csv's times do not increase"
    );
    let (first, last) = (rows[0].t, rows[rows.len() - 1].t);
    times
        .iter()
        .map(|&t| {
            ensure!(
                (first..=last).contains(&t),
                "t = {t} s is outside trajectory.csv's rows ({first} to {last} s)"
            );
            // The first row after t (t = last: the last row itself).
            let k = rows.partition_point(|r| r.t <= t);
            let row = if rows[k - 1].t == t {
                rows[k - 1]
            } else {
                hermite(&rows[k - 1], &rows[k], t)
            };
            evaluate(problem, row)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn instants_end_exactly_at_t_f_and_bad_rates_are_refused() {
        let t = instants(1.0, 4.0).unwrap();
        assert_eq!(t, [0.0, 0.25, 0.5, 0.75, 1.0]);
        let t = instants(0.9, 4.0).unwrap();
        assert_eq!(t, [0.0, 0.25, 0.5, 0.75, 0.9]);
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let e = instants(1.0, bad).unwrap_err().to_string();
            assert!(e.contains("--rate"), "{e}");
        }
        let e = instants(20.0, 1e9).unwrap_err().to_string();
        assert!(e.contains("more than") && e.contains("lower rate"), "{e}");
    }

    #[test]
    fn hermite_reproduces_a_quintic_and_its_derivatives() {
        // x(t) = t⁵ - 2t³ + t in every coordinate, scaled per coordinate.
        let f = |t: f64| {
            let s = Vector6::from_fn(|i, _| 1.0 + i as f64);
            TrajectoryRow {
                t,
                x: s * (t.powi(5) - 2.0 * t.powi(3) + t),
                xd: s * (5.0 * t.powi(4) - 6.0 * t * t + 1.0),
                xdd: s * (20.0 * t.powi(3) - 12.0 * t),
            }
        };
        let (r0, r1) = (f(0.3), f(1.1));
        for t in [0.3, 0.5, 0.77, 1.1] {
            let (h, e) = (hermite(&r0, &r1, t), f(t));
            // A quintic is in the interpolant's space: equal to rounding (values ~10).
            for (a, b) in [(h.x, e.x), (h.xd, e.xd), (h.xdd, e.xdd)] {
                assert!((a - b).amax() < 1e-11, "t = {t}: {a} vs {b}");
            }
        }
    }
}
