//! Reading a task file and checking its values: [`Task::from_file`], [`Task::validate`]
//! (every value the types cannot check, naming the field), and the JSON reading with
//! messages that name the place (`start`, `optimizer.particles`) and skip a UTF-8
//! byte-order mark.

use std::path::Path;

use crate::error::{TaskError, count_within, invalid};
use crate::optimizer::MAX_ARCHIVE;
use crate::refine::RefineSpec;
use crate::sanity;
use crate::search::{MAX_BASINS, MAX_EXTRA_SIGMAS, MAX_POLISH_PASSES, MAX_STARTS};
use crate::task::{
    CostSpec, MAX_CLOCK_TOLERANCE, MAX_CONSTRAINT_ROUNDS, MAX_REFINE_SUBDIVISION, Orientation,
    Task, TimeSpec,
};
use crate::timing::{MAX_JERK, TimingSpec};

impl Task {
    /// Parse task JSON, not yet validated ([`Task::validate`]), its `robot` path as
    /// written: a byte-order mark skipped, errors with their place in the document
    /// ([`TaskError::ParseAt`], e.g. `optimizer.particles`).
    ///
    /// # Errors
    /// [`TaskError::Parse`] or [`TaskError::ParseAt`].
    pub fn parse(text: &str) -> Result<Self, TaskError> {
        dynamics::parse_json_with_path(text).map_err(|(path, source)| match path {
            Some(path) => TaskError::ParseAt { path, source },
            None => TaskError::Parse(source),
        })
    }

    /// Read a task file. The robot path is resolved against the task file's directory.
    ///
    /// # Errors
    /// [`TaskError`] naming the problem; values are checked by [`Task::validate`].
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self, TaskError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| TaskError::Io {
            path: path.display().to_string(),
            source,
        })?;
        let mut task = Task::parse(&text)?;
        if task.robot.is_relative() {
            let dir = path.parent().unwrap_or(Path::new("."));
            task.robot = dir.join(&task.robot);
        }
        task.validate()?;
        Ok(task)
    }

    /// Check every value that the types cannot: finite poses, positive times and limits,
    /// even Simpson intervals, etc.
    ///
    /// # Errors
    /// [`TaskError::Invalid`] naming the field.
    pub fn validate(&self) -> Result<(), TaskError> {
        for (name, pose) in [("start", &self.start), ("goal", &self.goal)] {
            if let Some(k) = pose.iter().position(|v| !v.is_finite()) {
                return Err(invalid(&format!("{name}[{k}]"), "not a finite number"));
            }
            if pose[4].cos().abs() < 1e-6 {
                return Err(invalid(
                    &format!("{name}[4]"),
                    "theta = ±pi/2 is the Euler angles' gimbal lock",
                ));
            }
        }
        match self.time {
            TimeSpec::Fixed(t) => {
                if !(t > 0.0 && t.is_finite()) {
                    return Err(invalid(
                        "time.fixed",
                        format!("travel time must be positive and finite, got {t}"),
                    ));
                }
            }
            TimeSpec::Free { min, max } => {
                if !(min > 0.0 && min.is_finite()) {
                    return Err(invalid(
                        "time.free.min",
                        format!("must be positive and finite, got {min}"),
                    ));
                }
                if !(max > min && max.is_finite()) {
                    return Err(invalid(
                        "time.free.max",
                        format!("must be finite and greater than min = {min}, got {max}"),
                    ));
                }
            }
        }
        if matches!(self.cost, CostSpec::Time) && matches!(self.time, TimeSpec::Fixed(_)) {
            return Err(invalid(
                "time",
                "the time cost needs a free travel time: {\"free\": {\"min\": .., \"max\": ..}}",
            ));
        }
        if let CostSpec::Mixed { mu, lambda } = self.cost {
            if !(0.0..=1.0).contains(&mu) {
                return Err(invalid(
                    "cost.mixed.mu",
                    format!("must be in [0, 1], got {mu}"),
                ));
            }
            if let Some(l) = lambda {
                if !(l > 0.0 && l.is_finite()) {
                    return Err(invalid(
                        "cost.mixed.lambda",
                        format!("must be positive and finite, got {l}"),
                    ));
                }
            }
        }
        if self.control_points < 6 {
            return Err(invalid(
                "control_points",
                format!(
                    "need at least 6 (three fixed at each end), got {}",
                    self.control_points
                ),
            ));
        }
        if self.orientation == Orientation::Constant {
            let d = (0..3)
                .map(|k| (self.start[3 + k] - self.goal[3 + k]).abs())
                .fold(0.0, f64::max);
            if d > 1e-12 {
                return Err(invalid(
                    "orientation",
                    "\"constant\" needs start and goal with the same angles; use \"varied\"",
                ));
            }
        }
        let l = &self.limits;
        for (name, v) in [
            ("limits.l_max", l.l_max),
            ("limits.ldot_max", l.ldot_max),
            ("limits.lddot_max", l.lddot_max),
            ("limits.f_max", l.f_max),
        ] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(invalid(
                    name,
                    format!("must be positive and finite, got {v}"),
                ));
            }
        }
        let tol = l.clock_tolerance;
        if !(0.0..=MAX_CLOCK_TOLERANCE).contains(&tol) {
            return Err(invalid(
                "limits.clock_tolerance",
                format!("must be in [0, {MAX_CLOCK_TOLERANCE}], got {tol}"),
            ));
        }
        if tol > 0.0 {
            let kept = match &self.timing {
                TimingSpec::TimeOptimal(o) => {
                    if !matches!(self.cost, CostSpec::Time) {
                        Err("the time cost only (the mixed cost slows its timing down)")
                    } else if o.smooth.is_some() || o.jerk.is_some() {
                        Err("the bang-bang timing only, not with `smooth` or `jerk`")
                    } else {
                        Ok(())
                    }
                }
                _ => Err(
                    "the time-optimal timing only (\"timing\": \"time-optimal\"); a uniform-clock plan reports its own in check.time_scaling",
                ),
            };
            if let Err(why) = kept {
                return Err(invalid(
                    "limits.clock_tolerance",
                    format!("is kept by {why}"),
                ));
            }
        }
        if !(l.l_min >= 0.0 && l.l_min < l.l_max) {
            return Err(invalid(
                "limits.l_min",
                format!("must be in [0, l_max = {}), got {}", l.l_max, l.l_min),
            ));
        }
        for (k, w) in self.penalty.weights.iter().enumerate() {
            if !(*w >= 0.0 && w.is_finite()) {
                return Err(invalid(
                    &format!("penalty.weights[{k}]"),
                    format!("must be non-negative and finite, got {w}"),
                ));
            }
        }
        let r = &self.resolution;
        if r.simpson_intervals < 2 || r.simpson_intervals % 2 != 0 {
            return Err(invalid(
                "resolution.simpson_intervals",
                format!("must be even and at least 2, got {}", r.simpson_intervals),
            ));
        }
        if !(r.node_margin >= 0.0 && r.node_margin < 0.5) {
            return Err(invalid(
                "resolution.node_margin",
                format!("must be in [0, 0.5), got {}", r.node_margin),
            ));
        }
        if !(r.point_margin >= 0.0 && r.point_margin < 0.5) {
            return Err(invalid(
                "resolution.point_margin",
                format!("must be in [0, 0.5), got {}", r.point_margin),
            ));
        }
        if !(1..=MAX_REFINE_SUBDIVISION).contains(&r.refine_subdivision) {
            return Err(invalid(
                "resolution.refine_subdivision",
                format!(
                    "must be in 1..={MAX_REFINE_SUBDIVISION} (1 = off; each step adds that many constraint points per Simpson interval), got {}",
                    r.refine_subdivision
                ),
            ));
        }
        if r.constraint_rounds > MAX_CONSTRAINT_ROUNDS {
            return Err(invalid(
                "resolution.constraint_rounds",
                format!(
                    "must be at most {MAX_CONSTRAINT_ROUNDS} (each round is a local re-optimisation), got {}",
                    r.constraint_rounds
                ),
            ));
        }
        if r.check_samples < 2 {
            return Err(invalid(
                "resolution.check_samples",
                format!("must be at least 2, got {}", r.check_samples),
            ));
        }
        if r.output_samples < 2 {
            return Err(invalid(
                "resolution.output_samples",
                format!("must be at least 2, got {}", r.output_samples),
            ));
        }
        let s = &self.search;
        if !(s.position_margin >= 0.0 && s.position_margin.is_finite()) {
            return Err(invalid(
                "search.position_margin",
                "must be non-negative and finite",
            ));
        }
        if !(s.angle_margin >= 0.0 && s.angle_margin.is_finite()) {
            return Err(invalid(
                "search.angle_margin",
                "must be non-negative and finite",
            ));
        }
        count_within("search.basins", s.basins, MAX_BASINS)?;
        count_within("search.starts", s.starts, MAX_STARTS)?;
        if s.extra_sigmas.len() > MAX_EXTRA_SIGMAS {
            return Err(invalid(
                "search.extra_sigmas",
                format!(
                    "at most {} steps (each is a refinement of every basin), got {}",
                    MAX_EXTRA_SIGMAS,
                    s.extra_sigmas.len()
                ),
            ));
        }
        for (i, &sigma) in s.extra_sigmas.iter().enumerate() {
            if !(sigma > 0.0 && sigma <= 1.0) {
                return Err(invalid(
                    &format!("search.extra_sigmas[{i}]"),
                    format!("must be in (0, 1] (a fraction of each box width), got {sigma}"),
                ));
            }
        }
        if !s.extra_sigmas.is_empty() && matches!(self.refine, RefineSpec::Off) {
            return Err(invalid(
                "search.extra_sigmas",
                "steps of the refinement, which is off (\"refine\": false)",
            ));
        }
        if let Some(c) = &s.continuation {
            c.validate(!matches!(self.refine, RefineSpec::Off))?;
        }
        count_within("search.polish_passes", s.polish_passes, MAX_POLISH_PASSES)?;
        if let Some(a) = self.optimizer.archive
            && a.capacity > MAX_ARCHIVE
        {
            return Err(invalid(
                "optimizer.archive.capacity",
                format!(
                    "must be at most {} (only the first search.basins members are refined), \
                     got {}",
                    MAX_ARCHIVE, a.capacity
                ),
            ));
        }
        validate_timing(self)?;
        self.refine.validate()?;
        sanity::check(self)?;
        self.optimizer.check().map_err(|(setting, problem)| {
            invalid(
                "optimizer",
                format!("invalid setting `{setting}`: {problem}"),
            )
        })?;
        Ok(())
    }
}

/// Check the timing option against the rest of the task.
fn validate_timing(task: &Task) -> Result<(), TaskError> {
    let TimingSpec::TimeOptimal(o) = task.timing else {
        return Ok(());
    };
    if !matches!(task.cost, CostSpec::Time | CostSpec::Mixed { .. }) {
        return Err(invalid(
            "timing",
            "\"time-optimal\" applies to the time and mixed costs (a force or energy cost at the fastest timing is not what either asks for)",
        ));
    }
    if !matches!(task.time, TimeSpec::Free { .. }) {
        return Err(invalid(
            "timing",
            "\"time-optimal\" chooses the travel time: it needs \"time\": {\"free\": {...}}",
        ));
    }
    for (name, v) in [
        ("timing.time-optimal.grid", o.grid),
        ("timing.time-optimal.final_grid", o.final_grid),
        ("timing.time-optimal.mixed_grid", o.mixed_grid),
    ] {
        if !(2..=100_000).contains(&v) {
            return Err(invalid(name, format!("must be in [2, 100000], got {v}")));
        }
    }
    if o.mixed_levels == 1 || o.mixed_levels > 2000 {
        return Err(invalid(
            "timing.time-optimal.mixed_levels",
            format!("must be 0 (off) or in [2, 2000], got {}", o.mixed_levels),
        ));
    }
    if o.rms_levels == 1 || o.rms_levels > 20_000 {
        return Err(invalid(
            "timing.time-optimal.rms_levels",
            format!(
                "must be 0 (the default rule) or in [2, 20000], got {}",
                o.rms_levels
            ),
        ));
    }
    if o.dominate_uniform {
        match task.cost {
            CostSpec::Mixed { mu, .. } if mu > 0.0 && mu < 1.0 => {}
            _ => {
                return Err(invalid(
                    "timing.time-optimal.dominate_uniform",
                    "applies to the mixed cost with 0 < mu < 1 (the time and energy it compares are the mixed cost's two terms)",
                ));
            }
        }
    }
    if let Some(w) = o.smooth {
        if !(w > 0.0 && w <= 0.5) {
            return Err(invalid(
                "timing.time-optimal.smooth",
                format!("the window in s must be in (0, 0.5], got {w}"),
            ));
        }
    }
    if let Some(j) = o.jerk {
        if !(j > 0.0 && j <= MAX_JERK) {
            return Err(invalid(
                "timing.time-optimal.jerk",
                format!(
                    "the leg jerk limit must be in (0, {:e}] m/s^3, got {j}",
                    MAX_JERK
                ),
            ));
        }
        if o.smooth.is_some() {
            return Err(invalid(
                "timing.time-optimal.jerk",
                "a jerk limit and \"smooth\" exclude each other (the jerk-limited timing is already smooth)",
            ));
        }
    }
    Ok(())
}
