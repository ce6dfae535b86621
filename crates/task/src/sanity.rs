//! Checks on a task beyond the per-field ones of [`Task::validate`]: magnitudes that make
//! physical sense, and whether what the task asks for fits in memory and time, estimated
//! up front so that a huge size is refused with the estimate and the limit instead of
//! aborting (or running for days) later.

use crate::error::{TaskError, invalid};
use crate::refine::RefineSpec;
use crate::search::{REOPT_ITERATIONS, REOPT_PARTICLES};
use crate::task::{CostSpec, Orientation, Task, TimeSpec};

/// Estimated memory a task may use, bytes: 4 GiB (a default task needs a few MB).
pub const MEMORY_LIMIT_BYTES: f64 = 4.0 * 1024.0 * 1024.0 * 1024.0;
/// Inverse-dynamics evaluations a task may ask for: 1e10, about three hours on one core
/// at the measured ~1 µs each (the default task needs 6.3e5, a third of a second).
pub const WORK_LIMIT_EVALUATIONS: f64 = 1e10;
/// Largest `|position|` of `start` and `goal`, and largest `search.position_margin`, m.
pub const MAX_ABS_POSITION: f64 = dynamics::MAX_ABS_COORDINATE;
/// Largest `|angle|` of `start` and `goal`, and largest `search.angle_margin`, rad.
pub const MAX_ABS_ANGLE: f64 = 100.0;
/// Travel times (fixed, or the free bounds) must lie in `[MIN_TIME, MAX_TIME]`, s.
pub const MIN_TIME: f64 = 1e-3;
/// See [`MIN_TIME`].
pub const MAX_TIME: f64 = 1e6;

/// Bytes per Simpson node: the grid's basis values (~128 B) plus per worker thread the
/// sampled path (3 × 6 × 8 B) and the per-node values (3 × 8 B), rounded up.
const NODE_BYTES: f64 = 128.0;
const NODE_BYTES_PER_THREAD: f64 = 192.0;
/// Bytes per dense-check sample: the evaluated row (352 B) and its CSV text (~1 KB).
pub const SAMPLE_BYTES: f64 = 1536.0;
/// Bytes per particle and dimension: position, velocity, best position, scratch.
const PARTICLE_DIM_BYTES: f64 = 32.0;
/// Bytes per iteration of recorded history (the optimiser's and the plan's copy).
const ITERATION_BYTES: f64 = 32.0;

fn bounded(field: &str, v: f64, lo: f64, hi: f64, unit: &str) -> Result<(), TaskError> {
    if !(lo..=hi).contains(&v) {
        return Err(invalid(
            field,
            format!("{v:e} {unit} is outside the accepted [{lo:e}, {hi:e}] {unit}"),
        ));
    }
    Ok(())
}

/// Magnitudes (after the per-field checks, so values are finite and signed right).
fn magnitudes(t: &Task) -> Result<(), TaskError> {
    for (name, pose) in [("start", &t.start), ("goal", &t.goal)] {
        for k in 0..6 {
            let (max, unit) = if k < 3 {
                (MAX_ABS_POSITION, "m")
            } else {
                (MAX_ABS_ANGLE, "rad")
            };
            bounded(&format!("{name}[{k}]"), pose[k], -max, max, unit)?;
        }
    }
    match t.time {
        TimeSpec::Fixed(tf) => bounded("time.fixed", tf, MIN_TIME, MAX_TIME, "s")?,
        TimeSpec::Free { min, max } => {
            bounded("time.free.min", min, MIN_TIME, MAX_TIME, "s")?;
            bounded("time.free.max", max, MIN_TIME, MAX_TIME, "s")?;
        }
    }
    let l = &t.limits;
    bounded("limits.l_max", l.l_max, 0.0, MAX_ABS_POSITION, "m")?;
    bounded("limits.ldot_max", l.ldot_max, 0.0, 1e4, "m/s")?;
    bounded("limits.lddot_max", l.lddot_max, 0.0, 1e6, "m/s^2")?;
    bounded("limits.f_max", l.f_max, 0.0, 1e12, "N")?;
    for (k, w) in t.penalty.weights.iter().enumerate() {
        bounded(&format!("penalty.weights[{k}]"), *w, 0.0, 1e15, "")?;
    }
    if let CostSpec::Mixed {
        lambda: Some(lambda),
        ..
    } = t.cost
    {
        bounded("cost.mixed.lambda", lambda, 0.0, 1e12, "J/s")?;
    }
    bounded(
        "search.position_margin",
        t.search.position_margin,
        0.0,
        MAX_ABS_POSITION,
        "m",
    )?;
    bounded(
        "search.angle_margin",
        t.search.angle_margin,
        0.0,
        MAX_ABS_ANGLE,
        "rad",
    )?;
    Ok(())
}

/// What a task will cost: estimated peak memory (bytes, by part) and inverse-dynamics
/// evaluations.
#[derive(Debug, Clone, PartialEq)]
pub struct SizeEstimate {
    /// `(field, bytes)` of each part: Simpson grid, swarm, history, dense check.
    pub memory_parts: Vec<(&'static str, f64)>,
    /// Inverse-dynamics evaluations of the optimisation and the check.
    pub evaluations: f64,
    /// The part of `evaluations` the polish after the rounds may spend (`search.polish`
    /// times `search.polish_passes`, each pass dense-checked).
    pub polish_evaluations: f64,
}

impl SizeEstimate {
    /// Of a task (sizes only; valid or not otherwise), for `threads` worker threads.
    pub fn of(t: &Task, threads: usize) -> Self {
        // f64 throughout: the products of absurd sizes must not overflow.
        let segments = t.control_points.saturating_sub(3) as f64;
        let nodes = segments * (t.resolution.simpson_intervals as f64 + 1.0);
        let per_point = match t.orientation {
            Orientation::Constant => 3.0,
            Orientation::Varied => 6.0,
        };
        let dim = t.control_points.saturating_sub(6) as f64 * per_point + 1.0;
        let o = &t.optimizer;
        let particles = o.particles as f64;
        let iterations = o.max_iterations as f64 + 1.0;
        let mut evaluations = particles * iterations;
        if let Some(m) = o.max_evaluations {
            evaluations = evaluations.min(m as f64);
        }
        evaluations *= t.search.starts as f64;
        // Every basin is refined once per step: `refine.sigma` and `search.extra_sigmas`.
        // The continuation's second runs follow (their first stage is the runs above).
        let continued = match (&t.search.continuation, &t.refine) {
            (Some(c), RefineSpec::On(r)) => c.budget(r.evaluations),
            _ => 0.0,
        };
        let refinements =
            t.refine.budget() * t.search.basins as f64 * (1 + t.search.extra_sigmas.len()) as f64
                + continued;
        evaluations += refinements;
        // The subdivided refinement (when it runs) prices every limit at
        // `refine_subdivision − 1` extra instants per Simpson interval: in node
        // evaluations, as many refinements again at that many times the nodes.
        let subdivided = refinements * t.resolution.refine_subdivision.saturating_sub(1) as f64;
        let samples = t.resolution.check_samples as f64;
        let output = t.resolution.output_samples as f64;
        // The polish after the rounds: up to `polish_passes` runs, each dense-checked
        // (the rounds after the last are counted with the rounds below).
        let polish_passes = if t.search.polish > 0 {
            t.search.polish_passes as f64
        } else {
            0.0
        };
        let polish = polish_passes * (t.search.polish as f64 * nodes + samples);
        Self {
            memory_parts: vec![
                (
                    "resolution.simpson_intervals",
                    nodes * (NODE_BYTES + NODE_BYTES_PER_THREAD * threads as f64),
                ),
                (
                    "optimizer.particles",
                    particles * (dim * PARTICLE_DIM_BYTES + 48.0),
                ),
                ("optimizer.max_iterations", iterations * ITERATION_BYTES),
                ("resolution.check_samples", samples * SAMPLE_BYTES),
                ("resolution.output_samples", output * SAMPLE_BYTES),
                ("control_points", t.control_points as f64 * 6.0 * 8.0 * 4.0),
            ],
            // Each evaluation runs the inverse dynamics at every node; the progress report
            // re-evaluates the best path once per iteration; the check at every sample.
            // The constraint-point rounds: each a short swarm at the nodes and the points,
            // then a dense check (and the continuous det test, kinematics only) of its best.
            evaluations: (evaluations + iterations) * nodes
                + subdivided * nodes
                + polish
                + samples
                + output
                + t.resolution.constraint_rounds as f64
                    * ((REOPT_PARTICLES * (REOPT_ITERATIONS + 1)) as f64 * nodes + samples),
            polish_evaluations: polish,
        }
    }

    /// Total estimated memory, bytes.
    pub fn memory(&self) -> f64 {
        self.memory_parts.iter().map(|p| p.1).sum()
    }
}

fn human_bytes(b: f64) -> String {
    const GIB: f64 = 1024.0 * 1024.0 * 1024.0;
    if b >= 0.1 * GIB {
        format!("{:.3} GiB", b / GIB)
    } else {
        format!("{:.1} MiB", b / (1024.0 * 1024.0))
    }
}

/// Refuse a task whose estimated memory or work is beyond the limits.
fn sizes(t: &Task) -> Result<(), TaskError> {
    // The cores, not `rayon::current_num_threads()`: that would start rayon's global pool
    // as a side effect, and a later `--threads` could no longer set it up.
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let e = SizeEstimate::of(t, threads);
    let memory = e.memory();
    if memory > MEMORY_LIMIT_BYTES {
        let (field, part) = e
            .memory_parts
            .iter()
            .copied()
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .expect("parts listed");
        return Err(invalid(
            field,
            format!(
                "the task would need about {} of memory ({} of it for this field), more \
                 than the limit of {}",
                human_bytes(memory),
                human_bytes(part),
                human_bytes(MEMORY_LIMIT_BYTES)
            ),
        ));
    }
    if e.evaluations > WORK_LIMIT_EVALUATIONS && e.polish_evaluations > 0.5 * e.evaluations {
        return Err(invalid(
            "search.polish",
            format!(
                "the task asks for about {:.2e} inverse-dynamics evaluations, {:.2e} of them \
                 for the polish (search.polish × search.polish_passes × Simpson nodes), \
                 more than the limit of {WORK_LIMIT_EVALUATIONS:.0e} (about three hours on \
                 one core)",
                e.evaluations, e.polish_evaluations
            ),
        ));
    }
    if e.evaluations > WORK_LIMIT_EVALUATIONS {
        return Err(invalid(
            "optimizer",
            format!(
                "the task asks for about {:.2e} inverse-dynamics evaluations (particles × \
                 iterations × Simpson nodes, nodes = (control_points − 3) × \
                 (simpson_intervals + 1)), more than the limit of {WORK_LIMIT_EVALUATIONS:.0e} \
                 (about three hours on one core)",
                e.evaluations
            ),
        ));
    }
    Ok(())
}

/// All checks of this module, for [`Task::validate`].
pub(crate) fn check(t: &Task) -> Result<(), TaskError> {
    magnitudes(t)?;
    sizes(t)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn task(extra: &str) -> Result<Task, TaskError> {
        let text = format!(
            r#"{{"robot": "r.json", "start": [1.6, 0.2, 0.6, 0, 0, 0],
                "goal": [0.8, 0.1, 0.4, 0, 0, 0]{extra}}}"#
        );
        let t = Task::parse(&text)?;
        t.validate()?;
        Ok(t)
    }

    fn err(extra: &str) -> String {
        task(extra).unwrap_err().to_string()
    }

    #[test]
    fn sizes_that_cannot_fit_are_refused_with_estimate_and_limit() {
        let cases = [
            (
                r#", "resolution": {"simpson_intervals": 2000000000}"#,
                "resolution.simpson_intervals",
            ),
            (
                r#", "resolution": {"check_samples": 2000000000}"#,
                "resolution.check_samples",
            ),
            (
                r#", "resolution": {"output_samples": 2000000000}"#,
                "resolution.output_samples",
            ),
            (
                r#", "optimizer": {"particles": 1000000000000}"#,
                "optimizer.particles",
            ),
            (r#", "control_points": 1000000"#, "of memory"),
            (
                r#", "optimizer": {"max_iterations": 1000000000}"#,
                "optimizer.max_iterations",
            ),
            // Small in memory, but 1e9 evaluations × 45 nodes is days of work.
            (
                r#", "optimizer": {"particles": 10000, "max_iterations": 100000}"#,
                "`optimizer`: the task asks for about 4.50e10 inverse-dynamics evaluations",
            ),
        ];
        for (extra, field) in cases {
            let e = err(extra);
            assert!(e.contains(field), "`{e}` should name `{field}`");
            assert!(e.contains("more than the limit of"), "{e}");
        }
        let e = err(r#", "resolution": {"check_samples": 2000000000}"#);
        // 2e9 samples × 1536 B = 2861 GiB; the limit is 4 GiB.
        assert!(e.contains("2861.") && e.contains("4.000 GiB"), "{e}");
    }

    #[test]
    fn generous_sizes_are_allowed() {
        // Far beyond the chapter's (8 points, 8 intervals, 2001 samples, 40 × 350) and
        // still accepted.
        task(
            r#", "control_points": 40, "resolution": {"simpson_intervals": 64,
                "check_samples": 1000000}, "optimizer": {"particles": 400,
                "max_iterations": 2000}"#,
        )
        .unwrap();
        let e = SizeEstimate::of(&task("").unwrap(), 2);
        // The default task: 80 × 175 swarm and 3000 refinement evaluations for each of
        // up to 4 basins, of 45 nodes, plus 175, plus 20001 check samples and 2001 written
        // rows, plus 8 rounds of 20 × 61 evaluations and a dense check each.
        assert_eq!(
            e.evaluations,
            (80.0 * 175.0 + 4.0 * 3000.0 + 175.0) * 45.0
                + 20001.0
                + 2001.0
                + 8.0 * (20.0 * 61.0 * 45.0 + 20001.0)
        );
        // 20001 check rows of 1.5 kB dominate: about 31 MB (the 2001 written rows 3 MB).
        assert!(e.memory() < 40e6, "{}", e.memory());
    }

    #[test]
    fn absurd_magnitudes_are_refused_with_the_bound() {
        let cases = [
            (
                r#", "time": {"fixed": 1e-300}"#,
                "`time.fixed`: 1e-300 s is outside",
            ),
            (
                r#", "time": {"free": {"min": 1, "max": 1e300}}"#,
                "time.free.max",
            ),
            (r#", "limits": {"f_max": 1e300}"#, "limits.f_max"),
            (
                r#", "search": {"position_margin": 1e9}"#,
                "search.position_margin",
            ),
            (
                r#", "penalty": {"weights": [1e300, 1, 1, 1, 1]}"#,
                "penalty.weights[0]",
            ),
        ];
        for (extra, expected) in cases {
            let e = err(extra);
            assert!(e.contains(expected), "`{e}` should contain `{expected}`");
        }
        let e = task("")
            .map(|mut t| {
                t.start[0] = 1e200;
                t.validate().unwrap_err().to_string()
            })
            .unwrap();
        assert!(e.contains("start[0]"), "{e}");
    }

    #[test]
    fn wrong_lengths_and_a_bom_read_well() {
        let seven = r#"{"robot": "r.json", "start": [1.6, 0.2, 0.6, 0, 0, 0, 0],
            "goal": [0.8, 0.1, 0.4, 0, 0, 0]}"#;
        let e = Task::parse(seven).unwrap_err().to_string();
        assert!(
            e.contains("`start`") && e.contains("6 numbers") && e.contains("got 7"),
            "{e}"
        );
        assert!(!e.contains("trailing characters"), "{e}");
        let e = err(r#", "penalty": {"weights": [1, 2]}"#);
        assert!(
            e.contains("`penalty.weights`") && e.contains("got 2"),
            "{e}"
        );
        let e = err(r#", "optimizer": {"particles": "many"}"#);
        assert!(e.contains("optimizer"), "{e}");
        // Six numbers again, behind a byte-order mark.
        let six = seven.replacen("0, 0, 0, 0]", "0, 0, 0]", 1);
        let t = Task::parse(&format!("\u{feff}{six}")).unwrap();
        assert_eq!(t.start, [1.6, 0.2, 0.6, 0.0, 0.0, 0.0]);
    }
}
