//! The time cost's travel time in closed form (`search.closed_form_time`).
//!
//! Under the uniform clock `t = s·t_f` a path's *shape* (its free control points) fixes
//! the leg lengths `l(s)` and their derivatives in `s`; the travel time only scales
//! them. With `u = 1/t_f²`, at every node and constraint point and for every leg:
//!
//! - `l̇ = l'(s)·√u`, so `|l̇| ≤ l̇_max` ⇔ `u ≤ (l̇_max / l')²`;
//! - `l̈ = l''(s)·u`, so `|l̈| ≤ l̈_max` ⇔ `u ≤ l̈_max / |l''|`;
//! - `f = A(s)·u + G(s)`: the inverse dynamics is `M ẍ + D ẋ + G` with `D ẋ` quadratic in
//!   the rates, so `A = f(u = 1) − f(u = 0)`, and `|f| ≤ f_max` is an interval of `u`.
//!   It can have a lower end: where the static force `G` of a pose is over `f_max`, the
//!   motion's inertia (`A` of the other sign) brings it under, but only fast enough.
//! - With actuator data, the RMS rating `(1/t_f)∫ f² dt = ∫₀¹ (A·u + G)² ds` is a
//!   quadratic in `u` (an interval again), and the force–speed envelope is checked on the
//!   same samples at any `u` without another inverse dynamics; its bound is found by a
//!   bracketing root search.
//!
//! Every other limit the evaluation prices (lengths, `det(Jacob)`, joint angles, leg
//! interference) depends on the shape alone. So the shortest feasible travel time of a
//! shape is the one of the largest feasible `u`, clamped into the task's `time.free`
//! range. [`Problem::evaluate`] evaluates `project(x)`: the decision with its `t_f`
//! raised to the shape's shortest where it is shorter. The pseudo-cost is then
//! `max(t_f, t_f*(shape))` plus the shape's own penalties: it has no step or wall in
//! `t_f` below the shape's longest feasible one, and below `t_f*` it depends on the shape
//! alone, so the optimisers search the shape. The stages that take a point out of an
//! optimiser project it, so every decision the planner keeps carries the `t_f` it was
//! priced at. The evaluation at the chosen `t_f` scales the `t_f = 1` samples instead of
//! computing the inverse dynamics a third time.
//!
//! It applies under the time cost, the uniform clock and a free time (docs/log/planner.md,
//! "Travel time in closed form").

use dynamics::nalgebra::Vector6;
use spline::GridSamples;
use task::{CostSpec, TimeSpec};

use super::Problem;
use crate::base::penalty::Evaluation;
use dynamics::{InverseDynamics, Kinematics};

/// Relative slack kept below the bound on `u`, so the binding limit holds strictly at the
/// chosen `t_f` (the evaluation's test is `value > limit`, and the quantities at the
/// chosen `t_f`, scaled here or computed by the dense check, carry rounding of order
/// 1e-16): `t_f` is longer by 5e-10 of itself, far below any gap the planner measures.
const SLACK: f64 = 1e-9;

impl Problem {
    /// Whether the travel time of a decision is the shortest its shape allows (see the
    /// module doc) rather than the decision's own `t_f` coordinate.
    pub fn time_from_shape(&self) -> bool {
        self.task.search.closed_form_time
            && matches!(self.task.cost, CostSpec::Time)
            && matches!(self.task.timing, task::TimingSpec::Uniform)
            && matches!(self.task.time, TimeSpec::Free { .. })
    }

    /// The decision with its `t_f` raised to the shortest travel time its shape allows
    /// within the node and constraint-point limits (clamped into `time.free`) when it is
    /// shorter, under [`Problem::time_from_shape`]; the decision itself otherwise.
    /// Idempotent, and [`Problem::evaluate`] gives a decision and its projection the same
    /// evaluation. A `t_f` already long enough is kept, so a decision from a problem with
    /// more points (the subdivided refinement's) keeps its travel time on one with fewer.
    pub fn project(&self, decision: &[f64]) -> Vec<f64> {
        if !self.time_from_shape() {
            return decision.to_vec();
        }
        self.project_with_nodes(decision).0
    }

    /// [`Problem::project`] and the samples at `t_f = 1` it used, for
    /// [`Problem::evaluate_shortest`].
    fn project_with_nodes(&self, decision: &[f64]) -> (Vec<f64>, UnitPath) {
        let ((_, hi), nodes) = self.feasible_u(decision);
        // The largest feasible u is the shortest time. With no feasible u (lo > hi) the
        // time of hi is kept, and the penalties say what is broken.
        let TimeSpec::Free { min, max } = self.task.time else {
            unreachable!("time_from_shape needs a free time");
        };
        let shortest = (1.0 / (hi * (1.0 - SLACK)).sqrt()).clamp(min, max);
        let mut x = decision.to_vec();
        x[self.free_len] = x[self.free_len].max(shortest);
        (x, nodes)
    }

    /// [`Problem::evaluate`] under [`Problem::time_from_shape`]: the uniform-clock
    /// evaluation of the projection, its nodes' inverse dynamics scaled from the
    /// projection's samples instead of computed a third time.
    pub(super) fn evaluate_shortest(&self, decision: &[f64]) -> Evaluation {
        let (x, nodes) = self.project_with_nodes(decision);
        self.evaluate_uniform_with(&x, Some(&nodes))
    }

    /// The feasible range `[lo, hi]` of `u = 1/t_f²` within the time range: the largest
    /// lower and the least upper bound over the Simpson nodes and the constraint points
    /// (each with its own margin) of every leg's rate, acceleration and force limits, and
    /// with actuator data of the RMS limit (exact) and the force envelope (the largest
    /// `u` in the range that meets it, by [`largest_within`]). `lo > hi` when no travel
    /// time meets every limit.
    fn feasible_u(&self, decision: &[f64]) -> ((f64, f64), UnitPath) {
        let TimeSpec::Free { min, max } = self.task.time else {
            unreachable!("time_from_shape needs a free time");
        };
        let mut unit = decision.to_vec();
        unit[self.free_len] = 1.0;
        let spline = self.spline(&unit);
        let mut grid = GridSamples::for_grid(&self.grid, self.dim);
        self.grid
            .evaluate(&spline, &mut grid)
            .expect("grid matches the spline");
        let node_margin = self.task.resolution.node_margin;
        let nodes: Vec<Option<UnitNode>> = (0..self.grid.len())
            .map(|k| {
                let (p, v, a) = (grid.position(k), grid.velocity(k), grid.acceleration(k));
                self.unit_node(p, v, a, node_margin)
            })
            .collect();
        let mut points = Vec::with_capacity(self.points.len());
        let mut p = vec![0.0; self.dim];
        let (mut v, mut a) = (p.clone(), p.clone());
        for &s in &self.points {
            let t = s.clamp(0.0, 1.0);
            spline.position(t, &mut p).expect("t in range");
            spline.velocity(t, &mut v).expect("t in range");
            spline.acceleration(t, &mut a).expect("t in range");
            points.push(self.unit_node(&p, &v, &a, self.point_margin));
        }
        let node_samples = nodes.iter().map(|n| n.as_ref().map(|n| &n.sample));
        let samples = || {
            node_samples
                .clone()
                .chain(points.iter().map(|n| n.as_ref().map(|n| &n.sample)))
                .flatten()
        };
        let mut range = (1.0 / (max * max), 1.0 / (min * min));
        let mut meet = |(lo, hi): (f64, f64)| range = (range.0.max(lo), range.1.min(hi));
        for smp in samples() {
            meet(smp.affine_range());
        }
        let Some(acts) = self.robot.actuators() else {
            return (range, UnitPath { nodes, points });
        };
        // RMS force: (1/t_f)∫ f² dt = ∫₀¹ (A·u + G)² ds, a quadratic in u.
        let integrate = |f: &dyn Fn(&UnitSample, usize) -> f64, i: usize| {
            let vals: Vec<f64> = nodes
                .iter()
                .map(|n| n.as_ref().map_or(0.0, |n| f(&n.sample, i)))
                .collect();
            self.grid
                .integrate(spline.dt(), &vals)
                .expect("values per node")
        };
        for (i, act) in acts.iter().enumerate() {
            let c2 = integrate(&|n, i| n.slope[i] * n.slope[i], i);
            let c1 = 2.0 * integrate(&|n, i| n.slope[i] * n.stat[i], i);
            let c0 = integrate(&|n, i| n.stat[i] * n.stat[i], i);
            let cap = act.continuous_force * (1.0 - node_margin);
            meet(quadratic_below(c2, c1, c0 - cap * cap));
        }
        let (lo, hi) = range;
        // The envelope's largest excess over the samples (≤ 0: within it).
        let excess = |u: f64| {
            samples()
                .map(|smp| smp.envelope_excess(acts, u))
                .fold(f64::NEG_INFINITY, f64::max)
        };
        if lo > hi {
            return (range, UnitPath { nodes, points });
        }
        let g_hi = excess(hi);
        if g_hi <= 0.0 {
            return (range, UnitPath { nodes, points });
        }
        let g_lo = excess(lo);
        if g_lo > 0.0 {
            // Broken even at the longest time in range: the penalties say so there.
            return ((lo, lo), UnitPath { nodes, points });
        }
        let ok = largest_within(excess, (lo, g_lo), (hi, g_hi));
        ((lo, ok), UnitPath { nodes, points })
    }

    /// One sample of the unit-time path (`p`, `p'`, `p''` in `s`): its inverse dynamics
    /// at `t_f = 1` and at rest, and what the limits at `margin` say about `u`; `None` at
    /// a singular sample (the evaluation prices it).
    fn unit_node(&self, p: &[f64], v: &[f64], a: &[f64], margin: f64) -> Option<UnitNode> {
        let (x, xd, xdd) = self.task_state(p, v, a);
        let mut kin = Kinematics::default();
        // The forces at speed and at rest from one leg walk and one factorisation (bit for
        // bit two inverse dynamics).
        let (moving, resting) = self
            .robot
            .inverse_dynamics_and_static_with_kinematics(&x, &xd, &xdd, &mut kin)
            .ok()?;
        let [_, _, ldot_max, lddot_max, f_max] = self.tightened_limits(margin);
        let sample = UnitSample {
            rate: moving.rates.into(),
            acc: moving.accelerations.into(),
            slope: (moving.forces - resting).into(),
            stat: resting.into(),
            limits: [ldot_max, lddot_max, f_max],
            margin,
        };
        Some(UnitNode {
            lengths: moving.lengths,
            det_jacobian: moving.det_jacobian,
            pivot_ratio: moving.pivot_ratio,
            kin,
            sample,
        })
    }
}

/// The samples at `t_f = 1` of one shape: at the Simpson nodes and at the problem's
/// constraint points, in their order (`None` where singular).
pub(crate) struct UnitPath {
    pub(super) nodes: Vec<Option<UnitNode>>,
    pub(super) points: Vec<Option<UnitNode>>,
}

/// A sample of the path at `t_f = 1` as the evaluation needs it: what its inverse
/// dynamics there and at rest say (`sample`), what does not depend on the motion, and the
/// kinematics (for the machine limits).
pub(crate) struct UnitNode {
    lengths: Vector6<f64>,
    det_jacobian: f64,
    pivot_ratio: f64,
    kin: Kinematics,
    sample: UnitSample,
}

impl UnitNode {
    /// The inverse dynamics of this pose on the same path run in `t_f` (`l̇ ∝ 1/t_f`,
    /// `l̈ ∝ 1/t_f²`, `f = G + A/t_f²`), its kinematics written into `kin`.
    pub(crate) fn at(&self, t_f: f64, kin: &mut Kinematics) -> InverseDynamics {
        kin.clone_from(&self.kin);
        let w = 1.0 / t_f;
        let u = w * w;
        let s = &self.sample;
        InverseDynamics {
            forces: Vector6::from(s.stat) + Vector6::from(s.slope) * u,
            lengths: self.lengths,
            rates: Vector6::from(s.rate) * w,
            accelerations: Vector6::from(s.acc) * u,
            det_jacobian: self.det_jacobian,
            pivot_ratio: self.pivot_ratio,
        }
    }
}

/// The search for the envelope's bound stops when the bracket is this fraction of `u`:
/// `t_f` within `5e-11` of itself of the bound, well inside [`SLACK`].
const ENVELOPE_TOLERANCE: f64 = 1e-10;
/// At most this many steps of that search (bisection needs about 35 from the time
/// range's bracket; the Illinois steps, a few where the excess is smooth).
const ENVELOPE_STEPS: usize = 40;

/// The largest `u` found in `[a, b]` with `g(u) ≤ 0`, from `g(a) ≤ 0 < g(b)`: the
/// Illinois variant of regula falsi, which keeps the bracket, so the `u` returned always
/// has `g(u) ≤ 0` (if the steps run out, the bound is only less tight). The motor force
/// jumps where the power changes sign (`η` to `1/η`); a jump only slows the steps.
fn largest_within(
    g: impl Fn(f64) -> f64,
    (mut a, mut ga): (f64, f64),
    (mut b, mut gb): (f64, f64),
) -> f64 {
    let mut kept = 0i8; // +1: b kept by the last step, −1: a kept
    for _ in 0..ENVELOPE_STEPS {
        if b - a <= ENVELOPE_TOLERANCE * b {
            break;
        }
        let mut c = b - gb * (b - a) / (gb - ga);
        if !(c > a && c < b) {
            c = 0.5 * (a + b);
        }
        let gc = g(c);
        if gc <= 0.0 {
            a = c;
            ga = gc;
            if kept == 1 {
                gb *= 0.5; // b kept twice: pull the next step towards it
            }
            kept = 1;
        } else {
            b = c;
            gb = gc;
            if kept == -1 {
                ga *= 0.5;
            }
            kept = -1;
        }
    }
    a
}

/// One sample of the path at `t_f = 1`: at `u = 1/t_f²` leg `i` has rate
/// `rate[i]·√u`, acceleration `acc[i]·u` and force `slope[i]·u + stat[i]`.
struct UnitSample {
    rate: [f64; 6],
    acc: [f64; 6],
    slope: [f64; 6],
    stat: [f64; 6],
    /// `[l̇_max, l̈_max, f_max]` tightened by the sample's margin.
    limits: [f64; 3],
    /// The margin (node or point) the envelope is tightened by.
    margin: f64,
}

impl UnitSample {
    /// The range of `u` that meets the rate, acceleration and force limits. A force
    /// limit can bound `u` from below: where the static force `G` is over `f_max`, the
    /// motion's own inertia (`A` of the other sign) can bring it under, but only fast
    /// enough (the shortest `time-step` plans do this).
    fn affine_range(&self) -> (f64, f64) {
        let [ldot_max, lddot_max, f_max] = self.limits;
        let (mut lo, mut hi) = (0.0_f64, f64::INFINITY);
        for i in 0..6 {
            let rate = self.rate[i].abs();
            if rate > 0.0 {
                hi = hi.min((ldot_max / rate).powi(2));
            }
            let acc = self.acc[i].abs();
            if acc > 0.0 {
                hi = hi.min(lddot_max / acc);
            }
            // −f_max ≤ A·u + G ≤ f_max: A·u in [below, above].
            let (a, g) = (self.slope[i], self.stat[i]);
            let (below, above) = (-f_max - g, f_max - g);
            if a > 0.0 {
                lo = lo.max(below / a);
                hi = hi.min(above / a);
            } else if a < 0.0 {
                lo = lo.max(above / a);
                hi = hi.min(below / a);
            } else if below > 0.0 || above < 0.0 {
                return (f64::INFINITY, 0.0); // a static force over the limit at any speed
            }
        }
        (lo, hi)
    }

    /// The largest excess of a leg's motor force over the envelope at its speed,
    /// tightened by the margin, at `u` (as `model/actuation.rs` and `model/problem/points.rs` price it;
    /// ≤ 0 when every leg is within it).
    fn envelope_excess(&self, acts: &[actuator::Actuator; 6], u: f64) -> f64 {
        let w = u.sqrt();
        (0..6)
            .map(|i| {
                let (f, v) = (self.slope[i] * u + self.stat[i], self.rate[i] * w);
                let a = &acts[i];
                a.motor_force(f, v).abs() - a.max_force(v) * (1.0 - self.margin)
            })
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

/// The range of `u ≥ 0` where `c2·u² + c1·u + c0 ≤ 0` (`c2 ≥ 0`, an integral of
/// squares); empty (`lo > hi`) when there is none.
fn quadratic_below(c2: f64, c1: f64, c0: f64) -> (f64, f64) {
    const EMPTY: (f64, f64) = (f64::INFINITY, 0.0);
    if c2 <= 0.0 {
        return match c1 {
            c1 if c1 > 0.0 => (0.0, -c0 / c1),
            c1 if c1 < 0.0 => (-c0 / c1, f64::INFINITY),
            _ if c0 <= 0.0 => (0.0, f64::INFINITY),
            _ => EMPTY,
        };
    }
    let disc = c1 * c1 - 4.0 * c2 * c0;
    if disc < 0.0 {
        return EMPTY;
    }
    // The stable pair of roots.
    let q = -0.5 * (c1 + c1.signum() * disc.sqrt());
    let (r1, r2) = if q == 0.0 {
        (0.0, 0.0)
    } else {
        (q / c2, c0 / q)
    };
    (r1.min(r2).max(0.0), r1.max(r2))
}

#[cfg(test)]
mod tests;
