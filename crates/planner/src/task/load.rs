//! Reading a task file and checking its values: [`Task::from_file`], [`Task::validate`]
//! and the errors that name the field ([`TaskError`]).

#[allow(clippy::wildcard_imports)]
use super::*;

/// A task file problem, naming the field.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TaskError {
    /// The file could not be read.
    #[error("cannot read task file {path}: {source}")]
    Io {
        /// Path.
        path: String,
        /// Cause.
        source: std::io::Error,
    },
    /// Malformed JSON, unknown or missing field, wrong type.
    #[error("task JSON: {0}")]
    Parse(#[from] serde_json::Error),
    /// As [`TaskError::Parse`], at a known place in the file.
    #[error("task JSON, `{path}`: {source}")]
    ParseAt {
        /// Where, e.g. `optimizer.particles`.
        path: String,
        /// The problem.
        source: serde_json::Error,
    },
    /// A field has an invalid value.
    #[error("task field `{field}`: {problem}")]
    Invalid {
        /// Field path.
        field: String,
        /// What is wrong.
        problem: String,
    },
    /// The robot file named by `robot` failed to load.
    #[error("task field `robot` ({path}): {source}")]
    Robot {
        /// Resolved path.
        path: String,
        /// Cause.
        source: dynamics::RobotError,
    },
}

pub(crate) fn invalid(field: &str, problem: impl Into<String>) -> TaskError {
    TaskError::Invalid {
        field: field.into(),
        problem: problem.into(),
    }
}

/// A count of runs (basins, swarms) `field` must be in `1..=max`.
fn count_within(field: &str, v: usize, max: usize) -> Result<(), TaskError> {
    if (1..=max).contains(&v) {
        Ok(())
    } else {
        Err(invalid(
            field,
            format!("must be between 1 and {max}, got {v}"),
        ))
    }
}

impl Task {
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
        let mut task: Task = crate::sanity::parse(&text)?;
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
                crate::TimingSpec::TimeOptimal(o) => {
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
        count_within("search.basins", s.basins, crate::task::MAX_BASINS)?;
        count_within("search.starts", s.starts, crate::task::MAX_STARTS)?;
        if s.extra_sigmas.len() > crate::task::MAX_EXTRA_SIGMAS {
            return Err(invalid(
                "search.extra_sigmas",
                format!(
                    "at most {} steps (each is a refinement of every basin), got {}",
                    crate::task::MAX_EXTRA_SIGMAS,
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
        if !s.extra_sigmas.is_empty() && matches!(self.refine, crate::RefineSpec::Off) {
            return Err(invalid(
                "search.extra_sigmas",
                "steps of the refinement, which is off (\"refine\": false)",
            ));
        }
        if let Some(c) = &s.continuation {
            c.validate(!matches!(self.refine, crate::RefineSpec::Off))?;
        }
        count_within(
            "search.polish_passes",
            s.polish_passes,
            crate::task::MAX_POLISH_PASSES,
        )?;
        if let Some(a) = self.optimizer.archive
            && a.capacity > crate::task::MAX_ARCHIVE
        {
            return Err(invalid(
                "optimizer.archive.capacity",
                format!(
                    "must be at most {} (only the first search.basins members are refined), \
                     got {}",
                    crate::task::MAX_ARCHIVE,
                    a.capacity
                ),
            ));
        }
        crate::timing::validate(self)?;
        crate::refine::validate(self)?;
        crate::sanity::check(self)?;
        let mut opt = self.optimizer.clone();
        opt.seed = self.seed;
        opt.validate()
            .map_err(|e| invalid("optimizer", e.to_string()))?;
        Ok(())
    }
}
