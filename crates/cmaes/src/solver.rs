//! The (μ/μ_w, λ)-CMA-ES loop.

use std::collections::VecDeque;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use rayon::prelude::*;
use serde::Serialize;

use crate::error::CmaesError;
use crate::objective::Objective;
use crate::settings::{Bounds, Settings};

/// Which rule ended a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// The next generation would have exceeded [`Settings::evaluations`].
    Budget,
    /// The step fell below [`Settings::tol_x`].
    TolX,
    /// The costs stalled within [`Settings::tol_fun`].
    TolFun,
    /// The covariance's condition number passed `1e14` (numerically degenerate).
    Condition,
}

/// The outcome of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct CmaesResult {
    /// The best point evaluated (inside the box; the start if nothing was better).
    pub best_position: Vec<f64>,
    /// Its cost (never above [`CmaesResult::start_cost`]).
    pub best_cost: f64,
    /// Cost of the start point (`+∞` if it was not finite).
    pub start_cost: f64,
    /// Objective evaluations, including the start point's.
    pub evaluations: u64,
    /// Generations run.
    pub generations: usize,
    /// Why the run stopped.
    pub stop_reason: StopReason,
    /// Final `σ · max_i √C_ii`, box-relative.
    pub final_step: f64,
}

/// A configured run: settings and box, then [`Solver::run`] from a start point.
#[derive(Clone, Copy, Debug)]
pub struct Solver<'a> {
    settings: &'a Settings,
    bounds: &'a Bounds,
}

/// Condition number of `C` at which the run stops.
const MAX_CONDITION: f64 = 1e14;

impl<'a> Solver<'a> {
    /// A solver for `settings` over `bounds`.
    pub fn new(settings: &'a Settings, bounds: &'a Bounds) -> Self {
        Solver { settings, bounds }
    }

    /// Minimise `f` from `start`, evaluating each generation in parallel (rayon).
    ///
    /// # Errors
    /// Invalid settings or start point (before any evaluation), a failed
    /// eigendecomposition, or the objective's first error in index order.
    pub fn run<O>(&self, start: &[f64], f: &O) -> Result<CmaesResult, CmaesError<O::Error>>
    where
        O: Objective + Sync,
        O::Error: Send,
    {
        self.run_with(start, f, true)
    }

    /// As [`Solver::run`], all on the calling thread (bit-identical results).
    ///
    /// # Errors
    /// As [`Solver::run`].
    pub fn run_sequential<O>(
        &self,
        start: &[f64],
        f: &O,
    ) -> Result<CmaesResult, CmaesError<O::Error>>
    where
        O: Objective + Sync,
        O::Error: Send,
    {
        self.run_with(start, f, false)
    }

    fn run_with<O>(
        &self,
        start: &[f64],
        f: &O,
        parallel: bool,
    ) -> Result<CmaesResult, CmaesError<O::Error>>
    where
        O: Objective + Sync,
        O::Error: Send,
    {
        let s = self.settings;
        let b = self.bounds;
        s.validate().map_err(CmaesError::with_objective_error)?;
        let n = b.dim();
        if start.len() != n {
            return Err(CmaesError::InvalidStart(format!(
                "has {} coordinates, the box {n}",
                start.len()
            )));
        }
        if !b.contains(start) {
            return Err(CmaesError::InvalidStart(
                "lies outside the box or is not finite".into(),
            ));
        }
        let lambda = s.population_for(n);
        let p = Params::new(n, lambda);
        let mut rng = ChaCha8Rng::seed_from_u64(s.seed);

        let start_cost = sanitize(f.cost(start).map_err(CmaesError::Objective)?);
        let mut best = (start.to_vec(), start_cost);
        let mut evaluations = 1u64;

        let mut m = b.box_to_unit(start);
        let mut sigma = s.sigma;
        let mut c = identity(n);
        let mut p_sigma = vec![0.0; n];
        let mut p_c = vec![0.0; n];
        let mut eig = Eigen::identity(n);
        let hist_len = 10 + (30 * n).div_ceil(lambda);
        let mut history: VecDeque<f64> = VecDeque::with_capacity(hist_len + 1);
        let mut generations = 0usize;
        let mut stop_reason = StopReason::Budget;

        // Scratch: steps y_k = B D z_k, unit-cube points, box points, costs.
        let mut ys = vec![vec![0.0; n]; lambda];
        let mut unit = vec![vec![0.0; n]; lambda];
        let mut points = vec![vec![0.0; n]; lambda];
        let mut z = vec![0.0; n];

        while evaluations + lambda as u64 <= s.evaluations {
            // Sample on the calling thread, in a fixed order.
            for k in 0..lambda {
                for zj in z.iter_mut() {
                    *zj = StandardNormal.sample(&mut rng);
                }
                eig.apply_sqrt(&z, &mut ys[k]);
                for j in 0..n {
                    unit[k][j] = m[j] + sigma * ys[k][j];
                }
                let repaired: Vec<f64> = unit[k].iter().map(|v| v.clamp(0.0, 1.0)).collect();
                b.unit_to_box(&repaired, &mut points[k]);
            }
            let costs: Vec<Result<f64, O::Error>> = if parallel {
                points.par_iter().map(|x| f.cost(x)).collect()
            } else {
                points.iter().map(|x| f.cost(x)).collect()
            };
            evaluations += lambda as u64;
            generations += 1;
            let mut fx = Vec::with_capacity(lambda);
            for r in costs {
                fx.push(sanitize(r.map_err(CmaesError::Objective)?));
            }
            for k in 0..lambda {
                if fx[k] < best.1 {
                    best = (points[k].clone(), fx[k]);
                }
            }

            // Rank by cost plus a penalty on the distance the repair moved the sample.
            let mean_var = (0..n).map(|j| c[j * n + j]).sum::<f64>() / n as f64;
            let gamma = penalty_weight(&fx, sigma * sigma * mean_var);
            let fitness: Vec<f64> = (0..lambda)
                .map(|k| {
                    let d2: f64 = unit[k]
                        .iter()
                        .map(|v| (v - v.clamp(0.0, 1.0)).powi(2))
                        .sum();
                    if d2 == 0.0 { fx[k] } else { fx[k] + gamma * d2 }
                })
                .collect();
            let mut order: Vec<usize> = (0..lambda).collect();
            order.sort_by(|&a, &bb| fitness[a].total_cmp(&fitness[bb]).then(a.cmp(&bb)));

            // Mean (kept in the cube), evolution paths, covariance, step size.
            let m_old = m.clone();
            for j in 0..n {
                let v: f64 = (0..p.mu).map(|i| p.weights[i] * unit[order[i]][j]).sum();
                m[j] = v.clamp(0.0, 1.0);
            }
            let y_w: Vec<f64> = (0..n).map(|j| (m[j] - m_old[j]) / sigma).collect();
            let inv_y = eig.apply_inv_sqrt(&y_w);
            let cs = (p.c_sigma * (2.0 - p.c_sigma) * p.mu_eff).sqrt();
            for j in 0..n {
                p_sigma[j] = (1.0 - p.c_sigma) * p_sigma[j] + cs * inv_y[j];
            }
            let ps_norm = norm(&p_sigma);
            let decay = 1.0 - (1.0 - p.c_sigma).powi(2 * generations as i32);
            let h_sigma = ps_norm / decay.sqrt() < (1.4 + 2.0 / (n as f64 + 1.0)) * p.chi_n;
            let cc = (p.c_c * (2.0 - p.c_c) * p.mu_eff).sqrt();
            for j in 0..n {
                p_c[j] = (1.0 - p.c_c) * p_c[j] + if h_sigma { cc * y_w[j] } else { 0.0 };
            }
            let keep = 1.0 - p.c_1 - p.c_mu
                + if h_sigma {
                    0.0
                } else {
                    p.c_1 * p.c_c * (2.0 - p.c_c)
                };
            for i in 0..n {
                for j in 0..=i {
                    let rank_mu: f64 = (0..p.mu)
                        .map(|r| p.weights[r] * ys[order[r]][i] * ys[order[r]][j])
                        .sum();
                    let v = keep * c[i * n + j] + p.c_1 * p_c[i] * p_c[j] + p.c_mu * rank_mu;
                    c[i * n + j] = v;
                    c[j * n + i] = v;
                }
            }
            sigma *= ((p.c_sigma / p.d_sigma) * (ps_norm / p.chi_n - 1.0)).exp();
            let max_sd = (0..n).map(|j| c[j * n + j].sqrt()).fold(0.0, f64::max);
            // Never a step wider than the cube itself.
            if sigma * max_sd > 1.0 {
                sigma = 1.0 / max_sd;
            }
            eig = Eigen::of(&c, n).map_err(CmaesError::Eigen)?;

            // Stopping rules.
            if sigma * max_sd < s.tol_x {
                stop_reason = StopReason::TolX;
                break;
            }
            if eig.condition() > MAX_CONDITION {
                stop_reason = StopReason::Condition;
                break;
            }
            history.push_back(fx[order[0]]);
            if history.len() > hist_len {
                history.pop_front();
            }
            if history.len() == hist_len && stalled(&history, &fx, s.tol_fun, best.1) {
                stop_reason = StopReason::TolFun;
                break;
            }
        }
        let max_sd = (0..n).map(|j| c[j * n + j].sqrt()).fold(0.0, f64::max);
        Ok(CmaesResult {
            best_position: best.0,
            best_cost: best.1,
            start_cost,
            evaluations,
            generations,
            stop_reason,
            final_step: sigma * max_sd,
        })
    }
}

/// NaN and ±∞ count as the worst cost.
fn sanitize(v: f64) -> f64 {
    if v.is_finite() { v } else { f64::INFINITY }
}

/// Weight of the squared (cube-relative) repair distance: a sample one step outside the
/// box costs about the population's inter-quartile cost range, so the penalty ranks
/// on the same scale as the costs whatever their unit.
fn penalty_weight(fx: &[f64], step2: f64) -> f64 {
    let mut finite: Vec<f64> = fx.iter().copied().filter(|v| v.is_finite()).collect();
    if finite.is_empty() || !(step2 > 0.0) {
        return 1.0;
    }
    finite.sort_by(f64::total_cmp);
    let k = finite.len() - 1;
    let iqr = finite[(3 * k) / 4] - finite[k / 4];
    let scale = if iqr > 0.0 {
        iqr
    } else {
        finite[k / 2].abs().max(1.0)
    };
    let g = scale / step2;
    if g.is_finite() { g } else { f64::MAX }
}

fn stalled(history: &VecDeque<f64>, fx: &[f64], tol: f64, best: f64) -> bool {
    let (lo, hi) = history
        .iter()
        .chain(fx)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    hi.is_finite() && hi - lo <= tol * best.abs().max(1e-300)
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

fn identity(n: usize) -> Vec<f64> {
    let mut c = vec![0.0; n * n];
    for j in 0..n {
        c[j * n + j] = 1.0;
    }
    c
}

/// The strategy parameters of Hansen's tutorial (arXiv:1604.00772, Table 1).
struct Params {
    mu: usize,
    weights: Vec<f64>,
    mu_eff: f64,
    c_sigma: f64,
    d_sigma: f64,
    c_c: f64,
    c_1: f64,
    c_mu: f64,
    chi_n: f64,
}

impl Params {
    fn new(n: usize, lambda: usize) -> Self {
        let nf = n as f64;
        let mu = lambda / 2;
        let raw: Vec<f64> = (1..=mu)
            .map(|i| ((lambda as f64 + 1.0) / 2.0).ln() - (i as f64).ln())
            .collect();
        let sum: f64 = raw.iter().sum();
        let weights: Vec<f64> = raw.iter().map(|w| w / sum).collect();
        let mu_eff = 1.0 / weights.iter().map(|w| w * w).sum::<f64>();
        let c_sigma = (mu_eff + 2.0) / (nf + mu_eff + 5.0);
        let d_sigma = 1.0 + 2.0 * (((mu_eff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + c_sigma;
        let c_c = (4.0 + mu_eff / nf) / (nf + 4.0 + 2.0 * mu_eff / nf);
        let c_1 = 2.0 / ((nf + 1.3).powi(2) + mu_eff);
        let c_mu =
            (1.0 - c_1).min(2.0 * (mu_eff - 2.0 + 1.0 / mu_eff) / ((nf + 2.0).powi(2) + mu_eff));
        let chi_n = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
        Params {
            mu,
            weights,
            mu_eff,
            c_sigma,
            d_sigma,
            c_c,
            c_1,
            c_mu,
            chi_n,
        }
    }
}

/// `C = B diag(d²) Bᵀ`, from faer's self-adjoint eigensolver.
struct Eigen {
    n: usize,
    /// Eigenvectors, column `k` at `b[j * n + k]`.
    b: Vec<f64>,
    /// Square roots of the eigenvalues.
    d: Vec<f64>,
}

impl Eigen {
    fn identity(n: usize) -> Self {
        Eigen {
            n,
            b: identity(n),
            d: vec![1.0; n],
        }
    }

    fn of(c: &[f64], n: usize) -> Result<Self, String> {
        if c.iter().any(|v| !v.is_finite()) {
            return Err("non-finite covariance entry".into());
        }
        let m = faer::Mat::<f64>::from_fn(n, n, |i, j| c[i * n + j]);
        let evd = m
            .self_adjoint_eigen(faer::Side::Lower)
            .map_err(|e| format!("{e:?}"))?;
        let u = evd.U();
        let s = evd.S().column_vector();
        let max = (0..n).map(|k| s[k]).fold(0.0, f64::max);
        // Rounding can leave an eigenvalue of a positive-definite C slightly negative.
        let floor = max * 1e-300_f64.max(f64::EPSILON * 1e-6);
        let d = (0..n).map(|k| s[k].max(floor).sqrt()).collect();
        let mut b = vec![0.0; n * n];
        for j in 0..n {
            for k in 0..n {
                b[j * n + k] = u[(j, k)];
            }
        }
        Ok(Eigen { n, b, d })
    }

    /// `out = B D z`.
    fn apply_sqrt(&self, z: &[f64], out: &mut [f64]) {
        let n = self.n;
        for j in 0..n {
            out[j] = (0..n).map(|k| self.b[j * n + k] * self.d[k] * z[k]).sum();
        }
    }

    /// `B D⁻¹ Bᵀ y`.
    fn apply_inv_sqrt(&self, y: &[f64]) -> Vec<f64> {
        let n = self.n;
        let t: Vec<f64> = (0..n)
            .map(|k| (0..n).map(|j| self.b[j * n + k] * y[j]).sum::<f64>() / self.d[k])
            .collect();
        (0..n)
            .map(|j| (0..n).map(|k| self.b[j * n + k] * t[k]).sum())
            .collect()
    }

    fn condition(&self) -> f64 {
        let max = self.d.iter().copied().fold(0.0, f64::max);
        let min = self.d.iter().copied().fold(f64::INFINITY, f64::min);
        (max / min).powi(2)
    }
}
