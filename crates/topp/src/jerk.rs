//! Jerk-limited minimum-time parametrisation: the problem of [`crate::solve`] plus
//! third-order constraints, by sequential convex programming (SCP) on the convex
//! formulation of Verscheure et al. (2009), each convex step solved by the conic
//! interior-point solver `clarabel`.
//!
//! **Third-order constraints.** A quantity `q(s)` of the path (a leg length) with
//! derivatives `q', q'', q'''` at a grid point has the time derivatives `q̇ = q'ṡ`,
//! `q̈ = q's̈ + q''ṡ²` and `q⃛ = q's⃛ + 3q''ṡs̈ + q'''ṡ³`; [`ThirdOrder`] bounds `|q⃛|`.
//!
//! **Discretisation (continuous `s̈`).** Variables are the node values `x_i = ṡ²` and
//! `a_i = s̈`; inside an interval `s̈` is linear in `s`, so `x_{i+1} = x_i + Δ_i(a_i +
//! a_{i+1})` exactly and `s⃛ = ṡ·(a_{i+1} − a_i)/Δ_i`. A rest end cannot start so (with
//! `s̈ = 0` at rest and `s̈` linear in `s` the path never leaves rest), so an interval at
//! a rest end has constant path jerk `j` instead, `s = j t³/6`: `s̈ = 0` at the rest point,
//! `x_1 = 1.5 Δ_0 a_1` (linear), time `3Δ_0/ṡ_1` and `s⃛ = a_1 ṡ_1/(3Δ_0)`. The
//! second-order constraints hold at every node with its own `(a_i, x_i)`; the
//! third-order ones at both ends of every interval.
//!
//! **Convex step.** Minimise `Σ w_i/(√x_i + √x_{i+1})` (`w_i = 2Δ_i`, `3Δ_i` in a rest
//! interval: the time for linear `ṡ²`), written with `c_i ≤ √x_i` and
//! `d_i (c_i + c_{i+1}) ≥ 1` as second-order cones; the first- and second-order
//! constraints are linear. A third-order row is `q⃛ = σ(L(a) + q'''x)` with `σ = √x` of a
//! node and `L` linear in `a`, i.e. `|L(a) + q'''x| ≤ limit/√x`: linear on the left,
//! convex on the right. Replacing the right side by its tangent at the current iterate
//! `x̄` (which lies below it), `(limit/√x̄)(1.5 − 0.5x/x̄)`, gives a convex *restriction*
//! (the convex–concave procedure): every step's point meets the true limits, the
//! current point is feasible for the next step, so the time never grows, and a fixed
//! point is a stationary point of the true problem. The first step linearises at the
//! TOPP-RA optimum, which breaks the limits, so each interval has an elastic slack priced
//! at `10 T*` per unit of relative excess (`T*` the unlimited optimum); it is zero once
//! a step is jerk-feasible. Steps stop when the time gains less than
//! `tolerance · T*`.
//!
//! **Exact finish.** The exact `|q⃛|` at both ends of every interval gives the smallest
//! uniform slow-down `κ` with every limit met (slowing by `κ` scales `q⃛` by `1/κ³`);
//! the second-order constraints are then checked at `κ` (slowing moves a force towards
//! its static value, which may itself be out of bounds). The reported time is
//! `∫ ds/ṡ` of the continuous profile (`JerkSolution`), not the convex step's estimate.

mod profile;

pub use profile::JerkSolution;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

use crate::error::ToppError;
use crate::problem::{Options, Problem};
use crate::solver::solve as solve_unlimited;

/// One third-order constraint at one grid point: `|q'·s⃛ + 3q''·ṡs̈ + q'''·ṡ³| ≤ limit`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThirdOrder {
    /// `q'`.
    pub d1: f64,
    /// `q''`.
    pub d2: f64,
    /// `q'''`.
    pub d3: f64,
    /// The bound on `|q⃛|` (positive and finite).
    pub limit: f64,
}

/// Iteration controls of the jerk-limited solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JerkOptions {
    /// Most convex steps (conic solves), the first one included.
    pub max_iterations: usize,
    /// Stop when a step lowers the objective by less than this share of the unlimited
    /// optimum's time.
    pub tolerance: f64,
}

impl Default for JerkOptions {
    fn default() -> Self {
        JerkOptions {
            max_iterations: 30,
            tolerance: 1e-5,
        }
    }
}

/// Price of one unit of relative jerk excess in one interval, in units of the unlimited
/// optimum's time: above any interval's share of `dT/d(log limit)` (at most `T/3` over
/// all intervals when the jerk bounds everywhere, `T ∝ limit^(-1/3)`), so that the
/// elastic penalty is exact (a converged step has no slack where a jerk-feasible step
/// exists nearby).
const EXCESS_PRICE: f64 = 10.0;

/// A third-order row: `q⃛ = σ_node·Σ coef·a_var + cubic·σ_node³`.
#[derive(Debug, Clone, Copy)]
struct JerkRow {
    interval: usize,
    /// Grid point whose speed `σ` the row uses.
    node: usize,
    lin: [(usize, f64); 3],
    cubic: f64,
    limit: f64,
}

impl JerkRow {
    fn l_of(&self, a: &[f64]) -> f64 {
        self.lin.iter().map(|&(j, c)| c * a[j]).sum()
    }

    fn exact(&self, x: &[f64], a: &[f64]) -> f64 {
        let sg = x[self.node].max(0.0).sqrt();
        sg * self.l_of(a) + self.cubic * sg * sg * sg
    }
}

/// Which intervals are rest intervals (see the module docs).
#[derive(Debug, Clone, Copy)]
struct Ends {
    rest_start: bool,
    rest_end: bool,
}

fn jerk_rows(problem: &Problem, third: &[ThirdOrder], ends: Ends) -> Vec<JerkRow> {
    let grid = problem.grid();
    let n = grid.len() - 1;
    let m3 = third.len() / grid.len();
    let mut rows = Vec::with_capacity(2 * n * m3);
    for i in 0..n {
        let d = grid[i + 1] - grid[i];
        for p in [i, i + 1] {
            for k in 0..m3 {
                let g = third[p * m3 + k];
                let row = if i == 0 && ends.rest_start {
                    // Constant s⃛ = a_1 σ_1/(3Δ); at s_0 also ṡ = s̈ = 0.
                    let at_rest = p == 0;
                    JerkRow {
                        interval: i,
                        node: 1,
                        lin: [
                            (1, g.d1 / (3.0 * d) + if at_rest { 0.0 } else { 3.0 * g.d2 }),
                            (0, 0.0),
                            (0, 0.0),
                        ],
                        cubic: if at_rest { 0.0 } else { g.d3 },
                        limit: g.limit,
                    }
                } else if i + 1 == n && ends.rest_end {
                    // Constant s⃛ = −a_{N−1} σ_{N−1}/(3Δ); at s_N also ṡ = s̈ = 0.
                    let at_rest = p == n;
                    JerkRow {
                        interval: i,
                        node: i,
                        lin: [
                            (
                                i,
                                -g.d1 / (3.0 * d) + if at_rest { 0.0 } else { 3.0 * g.d2 },
                            ),
                            (0, 0.0),
                            (0, 0.0),
                        ],
                        cubic: if at_rest { 0.0 } else { g.d3 },
                        limit: g.limit,
                    }
                } else {
                    JerkRow {
                        interval: i,
                        node: p,
                        lin: [(i + 1, g.d1 / d), (i, -g.d1 / d), (p, 3.0 * g.d2)],
                        cubic: g.d3,
                        limit: g.limit,
                    }
                };
                rows.push(row);
            }
        }
    }
    rows
}

/// Triplets and right-hand sides of one cone block (`A x + s = b`).
#[derive(Debug, Default)]
struct Block {
    i: Vec<usize>,
    j: Vec<usize>,
    v: Vec<f64>,
    b: Vec<f64>,
}

impl Block {
    fn row(&mut self, entries: &[(usize, f64)], rhs: f64) {
        let r = self.b.len();
        for &(j, v) in entries {
            if v != 0.0 {
                self.i.push(r);
                self.j.push(j);
                self.v.push(v);
            }
        }
        self.b.push(rhs);
    }

    /// `entries · x ≤ rhs` (a row of the nonnegative cone).
    fn le(&mut self, entries: &[(usize, f64)], rhs: f64) {
        self.row(entries, rhs);
    }
}

/// Variable layout: `x` (N+1), `a` (N+1), `c ≤ √x` (N+1), `d ≥ 1/(c_i + c_{i+1})` (N),
/// slack `w` (N).
#[derive(Debug, Clone, Copy)]
struct Layout {
    n: usize,
}

impl Layout {
    fn x(&self, p: usize) -> usize {
        p
    }
    fn a(&self, p: usize) -> usize {
        self.n + 1 + p
    }
    fn c(&self, p: usize) -> usize {
        2 * (self.n + 1) + p
    }
    fn d(&self, i: usize) -> usize {
        3 * (self.n + 1) + i
    }
    fn w(&self, i: usize) -> usize {
        3 * (self.n + 1) + self.n + i
    }
    fn len(&self) -> usize {
        3 * (self.n + 1) + 2 * self.n
    }
}

/// The convex step's result: `(x, a, objective)` (the objective with the slack's price).
type Step = (Vec<f64>, Vec<f64>, f64);

struct Scp<'a> {
    problem: &'a Problem,
    rows: Vec<JerkRow>,
    ends: Ends,
    x_start: f64,
    x_end: f64,
    /// Time weight of each interval.
    weight: Vec<f64>,
    price: f64,
}

impl Scp<'_> {
    fn n(&self) -> usize {
        self.problem.grid().len() - 1
    }

    /// The convex estimate of the travel time of node speeds `x`.
    fn model_time(&self, x: &[f64]) -> f64 {
        (0..self.n())
            .map(|i| self.weight[i] / (x[i].max(0.0).sqrt() + x[i + 1].max(0.0).sqrt()))
            .sum()
    }

    /// Relative jerk excess per interval, and the largest `|q⃛|/limit`.
    fn excess(&self, x: &[f64], a: &[f64]) -> (Vec<f64>, f64) {
        let mut e = vec![0.0; self.n()];
        let mut worst: f64 = 0.0;
        for r in &self.rows {
            let ratio = r.exact(x, a).abs() / r.limit;
            worst = worst.max(ratio);
            e[r.interval] = f64::max(e[r.interval], ratio - 1.0);
        }
        (e, worst)
    }

    /// One convex step around `(xb, ab)`.
    fn step(&self, xb: &[f64]) -> Result<Step, SolverStatus> {
        let pb = self.problem;
        let grid = pb.grid();
        let n = self.n();
        let v = Layout { n };
        // The solver's variable for s̈ is h·s̈ with h the mean interval, so that the
        // dynamics rows x_{i+1} − x_i − Δ_i(a_i + a_{i+1}) have coefficients near 1
        // (unscaled, the residual of those rows stalled above the solver's tolerance).
        let sa = n as f64 / (grid[n] - grid[0]);
        let (mut eq, mut ineq) = (Block::default(), Block::default());
        eq.row(&[(v.x(0), 1.0)], self.x_start);
        eq.row(&[(v.x(n), 1.0)], self.x_end);
        for i in 0..n {
            let d = grid[i + 1] - grid[i];
            if i == 0 && self.ends.rest_start {
                eq.row(&[(v.a(0), 1.0)], 0.0);
                eq.row(&[(v.x(1), 1.0), (v.a(1), -1.5 * d * sa)], 0.0);
            } else if i + 1 == n && self.ends.rest_end {
                eq.row(&[(v.a(n), 1.0)], 0.0);
                eq.row(&[(v.x(n - 1), 1.0), (v.a(n - 1), 1.5 * d * sa)], 0.0);
            } else {
                eq.row(
                    &[
                        (v.x(i + 1), 1.0),
                        (v.x(i), -1.0),
                        (v.a(i), -d * sa),
                        (v.a(i + 1), -d * sa),
                    ],
                    0.0,
                );
            }
        }
        for p in 0..=n {
            ineq.le(&[(v.x(p), -1.0)], 0.0);
            if pb.x_max(p).is_finite() {
                ineq.le(&[(v.x(p), 1.0)], pb.x_max(p));
            }
            for c in pb.constraints(p) {
                let e = [(v.a(p), c.a * sa), (v.x(p), c.b)];
                if c.hi.is_finite() {
                    ineq.le(&e, c.hi - c.c);
                }
                if c.lo.is_finite() {
                    ineq.le(&[(v.a(p), -c.a * sa), (v.x(p), -c.b)], c.c - c.lo);
                }
            }
        }
        for r in &self.rows {
            // |L(a) + cubic·x| ≤ limit/√x with the convex right side replaced by its
            // tangent at x̄ (below it): (limit/σ̄)(1.5 − 0.5 x/x̄). Scaled by σ̄/limit.
            let xn = xb[r.node];
            if !(xn > 0.0) {
                continue; // no bound at a standstill of the iterate (checked at the end)
            }
            let k = xn.sqrt() / r.limit;
            for sign in [1.0, -1.0] {
                let mut e: Vec<(usize, f64)> = r
                    .lin
                    .iter()
                    .map(|&(j, c)| (v.a(j), sign * k * c * sa))
                    .collect();
                e.push((v.x(r.node), sign * k * r.cubic + 0.5 / xn));
                e.push((v.w(r.interval), -1.0));
                ineq.le(&e, 1.5);
            }
        }
        for i in 0..n {
            ineq.le(&[(v.w(i), -1.0)], 0.0);
        }
        // Cones: (x_p + 1, 2c_p, x_p − 1) ∈ SOC ⇔ c_p² ≤ x_p, and
        // (d + e, d − e, 2) ∈ SOC ⇔ d·e ≥ 1 with e = c_i + c_{i+1}.
        let mut soc = Block::default();
        for p in 0..=n {
            soc.row(&[(v.x(p), -1.0)], 1.0);
            soc.row(&[(v.c(p), -2.0)], 0.0);
            soc.row(&[(v.x(p), -1.0)], -1.0);
        }
        for i in 0..n {
            soc.row(&[(v.d(i), -1.0), (v.c(i), -1.0), (v.c(i + 1), -1.0)], 0.0);
            soc.row(&[(v.d(i), -1.0), (v.c(i), 1.0), (v.c(i + 1), 1.0)], 0.0);
            soc.row(&[], 2.0);
        }
        let (m_eq, m_in, m_soc) = (eq.b.len(), ineq.b.len(), soc.b.len());
        let mut ii = eq.i;
        ii.extend(ineq.i.iter().map(|r| r + m_eq));
        ii.extend(soc.i.iter().map(|r| r + m_eq + m_in));
        let mut jj = eq.j;
        jj.extend(ineq.j);
        jj.extend(soc.j);
        let mut vv = eq.v;
        vv.extend(ineq.v);
        vv.extend(soc.v);
        let mut b = eq.b;
        b.extend(ineq.b);
        b.extend(soc.b);
        let nv = v.len();
        let a_mat = CscMatrix::new_from_triplets(m_eq + m_in + m_soc, nv, ii, jj, vv);
        let p_mat = CscMatrix::zeros((nv, nv));
        let mut q = vec![0.0; nv];
        for i in 0..n {
            q[v.d(i)] = self.weight[i];
            q[v.w(i)] = self.price;
        }
        let mut cones = vec![
            SupportedConeT::ZeroConeT(m_eq),
            SupportedConeT::NonnegativeConeT(m_in),
        ];
        cones.extend((0..(n + 1) + n).map(|_| SupportedConeT::SecondOrderConeT(3)));
        let settings = DefaultSettings {
            verbose: false,
            max_iter: 200,
            // 1e-7 relative: the time to 1e-7, far below what the grid resolves.
            tol_gap_abs: 1e-7,
            tol_gap_rel: 1e-7,
            tol_feas: 1e-7,
            ..DefaultSettings::default()
        };
        let mut solver = DefaultSolver::new(&p_mat, &q, &a_mat, &b, &cones, settings)
            .map_err(|_| SolverStatus::NumericalError)?;
        solver.solve();
        let sol = &solver.solution;
        if !matches!(
            sol.status,
            SolverStatus::Solved | SolverStatus::AlmostSolved
        ) {
            return Err(sol.status);
        }
        let mut x: Vec<f64> = (0..=n).map(|p| sol.x[v.x(p)].max(0.0)).collect();
        let mut a: Vec<f64> = (0..=n).map(|p| sol.x[v.a(p)] * sa).collect();
        // The equalities hold to the solver's tolerance; the fixed values exactly.
        x[0] = self.x_start;
        x[n] = self.x_end;
        if self.ends.rest_start {
            a[0] = 0.0;
        }
        if self.ends.rest_end {
            a[n] = 0.0;
        }
        let slack: f64 = (0..n).map(|i| sol.x[v.w(i)].max(0.0)).sum();
        let model = self.model_time(&x) + self.price * slack;
        Ok((x, a, model))
    }
}

/// The jerk-limited minimum-time timing of `problem` under `third` (`k` third-order
/// constraints per grid point, constraint `k` of point `i` at `third[i·k + k]`), from
/// `options`' end speeds (`options.discretisation` is not used: see the module docs).
///
/// # Errors
/// [`ToppError::Invalid`] for bad input (a rest-to-rest problem needs at least 3
/// intervals); the unlimited problem's [`ToppError::Infeasible`] when no timing exists
/// at all; [`ToppError::NoJerkLimitedTiming`] when the jerk-limited timing cannot meet
/// the other constraints (naming the grid point), or the conic solver fails.
pub fn solve(
    problem: &Problem,
    third: &[ThirdOrder],
    options: &Options,
    jerk: &JerkOptions,
) -> Result<JerkSolution, ToppError> {
    let grid = problem.grid();
    let np = grid.len();
    let n = np - 1;
    if third.is_empty() || third.len() % np != 0 {
        return Err(ToppError::invalid(
            "third",
            format!(
                "{} third-order constraints is not a positive multiple of the {np} grid points",
                third.len()
            ),
        ));
    }
    for (j, g) in third.iter().enumerate() {
        if !(g.d1.is_finite() && g.d2.is_finite() && g.d3.is_finite()) {
            return Err(ToppError::invalid(
                &format!("third[{j}]"),
                "d1, d2, d3 must be finite",
            ));
        }
        if !(g.limit > 0.0 && g.limit.is_finite()) {
            return Err(ToppError::invalid(
                &format!("third[{j}].limit"),
                format!("must be positive and finite, got {}", g.limit),
            ));
        }
    }
    if jerk.max_iterations == 0 {
        return Err(ToppError::invalid("max_iterations", "must be at least 1"));
    }
    let ends = Ends {
        rest_start: options.start_speed == 0.0,
        rest_end: options.end_speed == 0.0,
    };
    let rest_intervals = usize::from(ends.rest_start) + usize::from(ends.rest_end);
    if n < rest_intervals + 1 {
        return Err(ToppError::invalid(
            "grid",
            format!(
                "a jerk-limited timing with {rest_intervals} rest end(s) needs at least {} intervals, got {n}",
                rest_intervals + 1
            ),
        ));
    }
    // The unlimited optimum: its errors (no timing at all) are the answer, its speeds
    // the first linearisation point and its time the scale of the excess price.
    let topp = solve_unlimited(problem, options)?;
    let t_ref = topp.total_time;
    let weight: Vec<f64> = (0..n)
        .map(|i| {
            let d = grid[i + 1] - grid[i];
            let rest = (i == 0 && ends.rest_start) || (i + 1 == n && ends.rest_end);
            if rest { 3.0 * d } else { 2.0 * d }
        })
        .collect();
    let scp = Scp {
        problem,
        rows: jerk_rows(problem, third, ends),
        ends,
        x_start: options.start_speed.powi(2),
        x_end: options.end_speed.powi(2),
        weight,
        price: EXCESS_PRICE * t_ref,
    };
    let solver_error = |what: &str, status: SolverStatus| ToppError::NoJerkLimitedTiming {
        index: 0,
        s: grid[0],
        detail: format!("{what}: the conic solver ended with {status:?}"),
    };
    let (mut x, mut a, mut objective) = scp
        .step(&topp.x)
        .map_err(|s| solver_error("the continuous-sddot discretisation has no timing", s))?;
    let mut iterations = 1;
    while iterations < jerk.max_iterations {
        let (xc, ac, oc) = scp.step(&x).map_err(|s| solver_error("a convex step", s))?;
        iterations += 1;
        let gain = objective - oc;
        (x, a, objective) = (xc, ac, oc);
        if gain <= jerk.tolerance * t_ref {
            break;
        }
    }
    finish(problem, &scp, x, a, iterations, t_ref)
}

/// The exact check and the uniform slow-down of the module docs.
fn finish(
    problem: &Problem,
    scp: &Scp<'_>,
    x: Vec<f64>,
    a: Vec<f64>,
    iterations: usize,
    time_optimal: f64,
) -> Result<JerkSolution, ToppError> {
    let grid = problem.grid();
    let (_, worst) = scp.excess(&x, &a);
    let kappa = worst.cbrt().max(1.0);
    let mut sol = JerkSolution {
        s: grid.to_vec(),
        x,
        sdd: a,
        t: Vec::new(),
        total_time: 0.0,
        rest_start: scp.ends.rest_start,
        rest_end: scp.ends.rest_end,
        slowdown: 1.0,
        iterations,
        max_jerk_ratio: worst,
        time_optimal,
    };
    if kappa > 1.0 {
        sol = sol.slowed(kappa);
        sol.max_jerk_ratio = worst / kappa.powi(3);
    }
    for p in 0..grid.len() {
        for (k, c) in problem.constraints(p).iter().enumerate() {
            let v = c.a * sol.sdd[p] + c.b * sol.x[p] + c.c;
            // The conic solver meets the rows to ~1e-8 of their scale; 1e-7 of the
            // bound's size (at least 1e-9) separates that from a real excess.
            let tol = 1e-7 * c.lo.abs().max(c.hi.abs()).clamp(1e-2, 1e12);
            if v > c.hi + tol || v < c.lo - tol {
                return Err(ToppError::NoJerkLimitedTiming {
                    index: p,
                    s: grid[p],
                    detail: format!(
                        "meeting the jerk limits needs a slow-down of {kappa:.4} (largest |jerk|/limit {worst:.4} after {iterations} steps), and slowed, constraint {k} is {v} outside [{}, {}] (its static value is {})",
                        c.lo, c.hi, c.c
                    ),
                });
            }
        }
    }
    if let Err(i) = sol.compute_times() {
        return Err(ToppError::NoJerkLimitedTiming {
            index: i,
            s: grid[i],
            detail: "the timing stops in this interval".into(),
        });
    }
    Ok(sol)
}
