//! The planning problem of Section 3: decision vector ↔ B-spline path, pseudo-cost
//! (Eq. 31) with Simpson integration per segment, and penalties.

use crate::base::penalty::Evaluation;
use dynamics::nalgebra::Vector6;
use dynamics::{LegGeometry, Robot};
use spline::{RestToRestSpline, SampleGrid};

pub(crate) mod path;
pub(crate) mod points;
pub(crate) mod price;
pub(crate) mod shortest_time;
pub(crate) mod timed;
pub(crate) mod uniform;

use crate::base::error::PlanError;
use crate::base::extreme;
use crate::model::actuation;
use crate::model::machine;
use crate::model::workspace;
use crate::model::workspace::PointBox;
use task::{
    CostSpec, EnergyDefinition, LengthMeasure, Orientation, SearchBox, Task, TimeSpec, invalid,
};

/// A decision coordinate within this fraction of its range from a bound is reported
/// `on_bound` (1e-3: well inside the swarm's final spread, so "pressed against the bound"
/// rather than "near it by chance").
pub const ON_BOUND_FRACTION: f64 = 1e-3;

/// The uniform-clock plan's travel time and energy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Bound {
    /// The swarm's estimate of its travel time (its decision evaluated at the nodes), s.
    pub(crate) swarm_t_f: f64,
    /// The swarm's estimate of its energy (the task's definition), J.
    pub(crate) swarm_energy: f64,
    /// Its travel time, s.
    pub(crate) t_f: f64,
    /// Its energy on its dense check, J.
    pub(crate) energy: f64,
}

/// A validated planning problem: robot, task, search box and integration grid.
#[derive(Debug, Clone)]
pub struct Problem {
    robot: Robot,
    task: Task,
    dim: usize,
    n_segments: usize,
    grid: SampleGrid,
    start: Vec<f64>,
    goal: Vec<f64>,
    bounds: pso::Bounds,
    free_len: usize,
    lambda: f64,
    det_sign: f64,
    /// The dense check's near-zero threshold of `sign·det(Jacob)`:
    /// [`crate::base::extreme::NEAR_ZERO_DET_FRACTION`] of the smaller `|det|` of the two ends.
    near_zero_det: f64,
    /// Constraint points (fractions `t/t_f`), see `model/problem/points.rs`.
    points: Vec<f64>,
    /// Shortest and longest measured leg length and largest static force at the two
    /// (fixed, rest) ends: a margin never tightens a limit past them (see
    /// [`Problem::tightened_limits`]).
    end_extremes: [f64; 3],
    /// The margin at the constraint points (see [`Problem::with_constraint_points`]).
    point_margin: f64,
    energy: EnergyDefinition,
    /// The bound of `{"time-optimal": {"dominate_uniform": true}}` (`plan/dominance.rs`):
    /// `None` otherwise.
    dominance: Option<Bound>,
}

impl Problem {
    /// Build the problem, checking that the ends are feasible: within the length limits,
    /// not singular, and with static forces within `f_max` (a rest-to-rest path starts and
    /// ends at rest, so these are the forces there).
    ///
    /// # Errors
    /// [`PlanError::Task`] naming the field (`start`, `goal`, `limits...`).
    pub fn new(task: Task, robot: Robot) -> Result<Self, PlanError> {
        task.validate()?;
        let energy = actuation::energy_definition(&task, &robot)?;
        let lim = task.limits;
        let x0 = Vector6::from(task.start);
        let xf = Vector6::from(task.goal);
        let mut dets = [0.0; 2];
        let mut statics = [Vector6::zeros(); 2];
        let mut lengths = [Vector6::zeros(); 2];
        for (k, (name, x)) in [("start", &x0), ("goal", &xf)].into_iter().enumerate() {
            let kin = robot
                .kinematics(x)
                .map_err(|e| invalid(name, format!("pose is not reachable: {e}")))?;
            machine::check_end(&robot, &kin, name)?;
            for (i, leg) in kin.legs.iter().enumerate() {
                let l = measured_length(lim.length_applies_to, leg);
                if l < lim.l_min || l > lim.l_max {
                    return Err(invalid(
                        name,
                        format!(
                            "leg {} {} is {l:.4} m, outside [l_min, l_max] = [{}, {}] m",
                            i + 1,
                            match lim.length_applies_to {
                                LengthMeasure::Leg => "length",
                                LengthMeasure::Stroke => "stroke",
                            },
                            lim.l_min,
                            lim.l_max
                        ),
                    )
                    .into());
                }
            }
            let id = robot
                .inverse_dynamics(x, &Vector6::zeros(), &Vector6::zeros())
                .map_err(|e| invalid(name, format!("pose is singular: {e}")))?;
            if let Some(i) = (0..6).find(|&i| id.forces[i].abs() > lim.f_max) {
                return Err(invalid(
                    "limits.f_max",
                    format!(
                        "impossible at the {name}: holding it at rest needs |f_{}| = {:.1} N > f_max = {} N",
                        i + 1,
                        id.forces[i].abs(),
                        lim.f_max
                    ),
                )
                .into());
            }
            dets[k] = id.det_jacobian;
            statics[k] = id.forces;
            lengths[k] = id.lengths;
        }
        if dets[0].signum() != dets[1].signum() {
            return Err(invalid(
                "goal",
                format!(
                    "det(Jacob) is {:e} at the start and {:e} at the goal: the two poses lie in different \
                     singularity-free regions, so every path between them crosses a singularity",
                    dets[0], dets[1]
                ),
            )
            .into());
        }
        let dim = match task.orientation {
            Orientation::Constant => 3,
            Orientation::Varied => 6,
        };
        let n_segments = task.control_points - 3;
        let n_free = task.control_points - 6;
        let free_len = n_free * dim;
        let grid = SampleGrid::simpson(n_segments, task.resolution.simpson_intervals)
            .map_err(|e| invalid("resolution.simpson_intervals", e.to_string()))?;
        let point_box = match task.search.resolved(&task.timing) {
            SearchBox::Workspace => workspace::point_box(&robot, &task, dim, dets[0].signum()),
            SearchBox::Margin => margin_box(&task, dim),
        };
        let mut lower = Vec::with_capacity(free_len + 1);
        let mut upper = Vec::with_capacity(free_len + 1);
        for _ in 0..n_free {
            for c in 0..dim {
                let (lo, hi) = (point_box.lower[c], point_box.upper[c]);
                // A zero-width box (margin 0, equal coordinate) is widened by a hair so the
                // optimiser has a valid range; the coordinate stays put in effect.
                let hi = if hi > lo { hi } else { lo + 1e-9 };
                lower.push(lo);
                upper.push(hi);
            }
        }
        if let TimeSpec::Free { min, max } = task.time {
            lower.push(min);
            upper.push(max);
        }
        if lower.is_empty() {
            return Err(invalid(
                "control_points",
                "nothing to optimise: 6 control points with a fixed time leave no free variable; use 7 or more",
            )
            .into());
        }
        let bounds =
            pso::Bounds::new(lower, upper).map_err(|e| invalid("search", e.to_string()))?;
        let lambda = match task.cost {
            CostSpec::Mixed {
                lambda: Some(l), ..
            } => l,
            _ => {
                // E_ref: static estimate of the work to move every leg by its length change
                // against its mean holding force; T_ref: middle of the allowed travel time.
                let e_ref: f64 = (0..6)
                    .map(|i| {
                        0.5 * (statics[0][i].abs() + statics[1][i].abs())
                            * (lengths[1][i] - lengths[0][i]).abs()
                    })
                    .sum();
                let t_ref = match task.time {
                    TimeSpec::Fixed(t) => t,
                    TimeSpec::Free { min, max } => 0.5 * (min + max),
                };
                if e_ref > 0.0 { e_ref / t_ref } else { 1.0 }
            }
        };
        let measured = |k: usize, i: usize| match task.limits.length_applies_to {
            LengthMeasure::Leg => lengths[k][i],
            LengthMeasure::Stroke => lengths[k][i] - robot.legs()[i].upper_length,
        };
        let mut end_extremes = [f64::INFINITY, f64::NEG_INFINITY, 0.0f64];
        for k in 0..2 {
            for i in 0..6 {
                end_extremes[0] = end_extremes[0].min(measured(k, i));
                end_extremes[1] = end_extremes[1].max(measured(k, i));
                end_extremes[2] = end_extremes[2].max(statics[k][i].abs());
            }
        }
        let pick = |p: &[f64; 6]| p[..dim].to_vec();
        let task_point_margin = task.resolution.point_margin;
        Ok(Problem {
            start: pick(&task.start),
            goal: pick(&task.goal),
            det_sign: dets[0].signum(),
            near_zero_det: extreme::near_zero_det_threshold(dets[0], dets[1]),
            robot,
            task,
            dim,
            n_segments,
            grid,
            bounds,
            free_len,
            lambda,
            points: Vec::new(),
            end_extremes,
            point_margin: task_point_margin,
            energy,
            dominance: None,
        })
    }

    /// The task.
    pub fn task(&self) -> &Task {
        &self.task
    }

    /// Dimension of the path: 3 (constant orientation) or 6 (varied).
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Spline segments of the path (control points − 3).
    pub(crate) fn n_segments(&self) -> usize {
        self.n_segments
    }

    /// The robot.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// The decision box (free control points, then `t_f` if the time is free).
    pub fn bounds(&self) -> &pso::Bounds {
        &self.bounds
    }

    /// Which energy the energy and mixed costs use: the task's `energy`, or its default
    /// (`"electrical"` with actuator data, `"mechanical"` without).
    pub fn energy_definition(&self) -> EnergyDefinition {
        self.energy
    }

    /// The mixed cost's `λ` (J/s) in use.
    pub fn lambda(&self) -> f64 {
        self.lambda
    }

    /// How many leading decision coordinates decide a decision's cost: all of them, but
    /// for the `t_f` coordinate (the last, present with a free time) when the travel
    /// time follows from the path's shape, under [`Problem::time_from_shape`] or the time
    /// cost with the time-optimal timing. Two decisions that differ in the others only
    /// are one basin (`search/basins.rs`).
    pub fn shape_coordinates(&self) -> usize {
        let time_optimal_time = matches!(self.task.cost, CostSpec::Time)
            && matches!(self.task.timing, task::TimingSpec::TimeOptimal(_));
        if self.time_from_shape() || time_optimal_time {
            self.free_len
        } else {
            self.bounds.dim()
        }
    }

    /// Travel time encoded by a decision vector.
    pub fn travel_time(&self, decision: &[f64]) -> f64 {
        match self.task.time {
            TimeSpec::Fixed(t) => t,
            TimeSpec::Free { .. } => decision[self.free_len],
        }
    }

    /// The straight-line path (free points evenly on the start–goal segment) at the
    /// middle of the allowed time, clamped into the box: a natural initial guess.
    pub fn straight_line_guess(&self) -> Vec<f64> {
        let mut g = spline::straight_line_free(&self.start, &self.goal, self.n_segments)
            .expect("start and goal have the problem's dimension");
        if let TimeSpec::Free { min, max } = self.task.time {
            g.push(0.5 * (min + max));
        }
        for (k, v) in g.iter_mut().enumerate() {
            *v = v.clamp(self.bounds.lower()[k], self.bounds.upper()[k]);
        }
        g
    }

    /// The path of a decision vector.
    ///
    /// # Panics
    /// If `decision` does not have the box's dimension (the optimiser guarantees it).
    pub fn spline(&self, decision: &[f64]) -> RestToRestSpline {
        RestToRestSpline::new(
            &self.start,
            &self.goal,
            &decision[..self.free_len],
            self.n_segments,
            0.0,
            self.travel_time(decision),
        )
        .expect("decision vector inside the validated box")
    }

    /// Pose, rate and acceleration in task space from spline samples of the problem's
    /// dimension (constant orientation keeps the start's angles, at zero rates).
    pub fn task_state(
        &self,
        p: &[f64],
        v: &[f64],
        a: &[f64],
    ) -> (Vector6<f64>, Vector6<f64>, Vector6<f64>) {
        if self.dim == 6 {
            (
                Vector6::from_column_slice(p),
                Vector6::from_column_slice(v),
                Vector6::from_column_slice(a),
            )
        } else {
            let s = &self.task.start;
            (
                Vector6::new(p[0], p[1], p[2], s[3], s[4], s[5]),
                Vector6::new(v[0], v[1], v[2], 0.0, 0.0, 0.0),
                Vector6::new(a[0], a[1], a[2], 0.0, 0.0, 0.0),
            )
        }
    }

    /// The constraint points: instants (fractions `t/t_f` of the travel time) where every
    /// limit is also checked, besides the Simpson nodes (see `model/problem/points.rs`).
    pub fn constraint_points(&self) -> &[f64] {
        &self.points
    }

    /// This problem with `points` (fractions of the travel time, clamped into `[0, 1]`)
    /// as its constraint points, their limits tightened by `margin` (a fraction in
    /// `[0, 0.5)`, as `resolution.point_margin`).
    pub fn with_constraint_points(&self, points: Vec<f64>, margin: f64) -> Problem {
        let mut p = self.clone();
        p.points = points.into_iter().map(|s| s.clamp(0.0, 1.0)).collect();
        p.point_margin = margin.clamp(0.0, 0.49);
        p
    }

    /// The same problem with the bound of `dominate_uniform` (`plan/dominance.rs`): the swarm
    /// prices a travel time or energy above the bound's, and the final timing must meet
    /// it on the dense check.
    pub(crate) fn with_dominance(&self, bound: Bound) -> Problem {
        let mut p = self.clone();
        p.dominance = Some(bound);
        p
    }

    /// The same problem with `limits.f_max` multiplied by `factor` (`search.continuation`:
    /// its first refinement runs, search/refine.rs, and under `swarm_f_max_factor` the swarms,
    /// search/global.rs). The search box, the ends and every other limit stay as they are.
    pub(crate) fn with_f_max_factor(&self, factor: f64) -> Problem {
        let mut p = self.clone();
        p.task.limits.f_max *= factor;
        p
    }

    /// The same problem under the uniform clock (the timing is the only difference).
    pub(crate) fn with_uniform_clock(&self) -> Problem {
        let mut p = self.clone();
        p.task.timing = task::TimingSpec::Uniform;
        p.dominance = None;
        p
    }

    /// The bound of `dominate_uniform`, once the uniform-clock plan is known.
    pub(crate) fn dominance(&self) -> Option<&Bound> {
        self.dominance.as_ref()
    }

    /// The limits `[l_min, l_max, l̇_max, l̈_max, f_max]` tightened by the margin `m` (a
    /// fraction), but never past the values at the two ends: the ends are fixed and at
    /// rest, so a margin there could only price every path alike (a goal 0.5 % under
    /// `l_max` with a 1 % margin made every plan carry the same penalty).
    pub fn tightened_limits(&self, m: f64) -> [f64; 5] {
        let lim = self.task.limits;
        let [end_min_len, end_max_len, end_max_f] = self.end_extremes;
        [
            (lim.l_min * (1.0 + m)).min(end_min_len).max(lim.l_min),
            (lim.l_max * (1.0 - m)).max(end_max_len).min(lim.l_max),
            lim.ldot_max * (1.0 - m),
            lim.lddot_max * (1.0 - m),
            (lim.f_max * (1.0 - m)).max(end_max_f).min(lim.f_max),
        ]
    }

    /// The margin at the constraint points.
    pub fn point_margin(&self) -> f64 {
        self.point_margin
    }

    /// Names of the decision coordinates (`P3.x`, …, `t_f`): free control points are
    /// numbered as in `control_points` of `summary.json` (0 = the first of all `n + 3`).
    pub fn coordinate_names(&self) -> Vec<String> {
        const AXES: [&str; 6] = ["x", "y", "z", "psi", "theta", "phi"];
        let n_free = self.free_len / self.dim;
        let mut names = Vec::with_capacity(self.bounds.dim());
        for j in 0..n_free {
            for axis in AXES.iter().take(self.dim) {
                names.push(format!("P{}.{axis}", j + 3));
            }
        }
        if matches!(self.task.time, TimeSpec::Free { .. }) {
            names.push("t_f".into());
        }
        names
    }

    /// The decision coordinates within `ON_BOUND_FRACTION` of their range from a bound.
    pub fn on_bound(&self, decision: &[f64]) -> Vec<String> {
        let names = self.coordinate_names();
        (0..self.bounds.dim())
            .filter(|&k| {
                let (l, u) = (self.bounds.lower()[k], self.bounds.upper()[k]);
                let tol = ON_BOUND_FRACTION * (u - l);
                decision[k] - l <= tol || u - decision[k] <= tol
            })
            .map(|k| names[k].clone())
            .collect()
    }

    /// Sign of `det(Jacob)` at the start (the side of the singularity surface to stay on).
    pub fn det_sign(&self) -> f64 {
        self.det_sign
    }

    /// The dense check's near-zero threshold of `sign·det(Jacob)`
    /// ([`crate::base::extreme::NEAR_ZERO_DET_FRACTION`] of the smaller `|det|` at start and goal):
    /// a pose below it touches the singularity surface.
    pub fn near_zero_det(&self) -> f64 {
        self.near_zero_det
    }

    /// The pseudo-cost of Eq. 31 and its parts for a decision vector.
    pub fn evaluate(&self, decision: &[f64]) -> Evaluation {
        if let task::TimingSpec::TimeOptimal(o) = &self.task.timing {
            return self.evaluate_time_optimal(decision, o);
        }
        if self.time_from_shape() {
            return self.evaluate_shortest(decision);
        }
        self.evaluate_uniform(decision)
    }
}

/// The box of `"search": {"box": "margin"}`: the box spanned by start and goal, widened
/// by `position_margin` (positions) and `angle_margin` (angles).
fn margin_box(task: &Task, dim: usize) -> PointBox {
    let (mut lower, mut upper) = (Vec::new(), Vec::new());
    for c in 0..dim {
        let margin = if c < 3 {
            task.search.position_margin
        } else {
            task.search.angle_margin
        };
        lower.push(task.start[c].min(task.goal[c]) - margin);
        upper.push(task.start[c].max(task.goal[c]) + margin);
    }
    PointBox { lower, upper }
}

impl pso::Objective for Problem {
    type Error = std::convert::Infallible;

    fn cost(&self, x: &[f64]) -> Result<f64, Self::Error> {
        Ok(self.evaluate(x).pseudo_cost)
    }
}

pub(crate) fn measured_length(m: LengthMeasure, leg: &LegGeometry) -> f64 {
    match m {
        LengthMeasure::Leg => leg.length,
        LengthMeasure::Stroke => leg.stroke,
    }
}
