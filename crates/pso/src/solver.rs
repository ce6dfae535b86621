//! The optimiser loop.

use std::time::Instant;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

mod moves;

use crate::archive::Kept;
use crate::bounds::Bounds;
use crate::error::PsoError;
use crate::objective::Objective;
use crate::observe::{
    Control, HistoryEntry, IterationInfo, NoObserver, Observer, PersonalBest, PsoResult, StopReason,
};
use crate::settings::{InitialVelocity, Settings, Topology, Variant, VelocityClamp};

use moves::{ball_offset, clamp_velocity, draw, relative_change, ring_bests};

/// A configured run: settings, search box, optional initial guesses and an
/// optional observer. Reusable: each `run*` call starts afresh from the seed.
///
/// ```
/// use pso::{Bounds, Settings, Solver};
/// let bounds = Bounds::uniform(3, -1.0, 1.0)?;
/// let settings = Settings { max_iterations: 20, ..Settings::default() };
/// let mut iterations_seen = 0;
/// let result = Solver::new(&settings, &bounds)
///     .initial_guess(vec![0.1, 0.1, 0.1])
///     .observer(|info: &pso::IterationInfo<'_>| iterations_seen = info.iteration)
///     .run(&|x: &[f64]| x.iter().map(|v| v * v).sum::<f64>())?;
/// assert!(result.best_cost <= 0.03); // never worse than the injected guess
/// assert_eq!(iterations_seen, 20);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug)]
pub struct Solver<'a, B = NoObserver> {
    settings: &'a Settings,
    bounds: &'a Bounds,
    guesses: Vec<Vec<f64>>,
    observer: B,
}

impl<'a> Solver<'a, NoObserver> {
    /// A run with these settings over this box, without guesses or observer.
    pub fn new(settings: &'a Settings, bounds: &'a Bounds) -> Self {
        Solver {
            settings,
            bounds,
            guesses: Vec::new(),
            observer: NoObserver,
        }
    }
}
impl<'a, B: Observer> Solver<'a, B> {
    /// Injects a starting position: the first guess replaces particle 0's
    /// random initial position, the second particle 1's, and so on (their
    /// velocities are drawn as usual). At most [`Settings::particles`]
    /// guesses; each must have the bounds' dimension and lie inside them
    /// (checked when the run starts: [`PsoError::InvalidGuess`]).
    pub fn initial_guess(mut self, x: impl Into<Vec<f64>>) -> Self {
        self.guesses.push(x.into());
        self
    }

    /// Replaces the observer.
    pub fn observer<B2: Observer>(self, observer: B2) -> Solver<'a, B2> {
        Solver {
            settings: self.settings,
            bounds: self.bounds,
            guesses: self.guesses,
            observer,
        }
    }

    /// The observer, e.g. to read what it collected.
    pub fn observer_mut(&mut self) -> &mut B {
        &mut self.observer
    }

    /// Runs the swarm, evaluating each iteration's particles in parallel on
    /// the current rayon thread pool.
    ///
    /// The result is bit-identical to [`Solver::run_sequential`] and does not
    /// depend on the number of threads: all random numbers are drawn on the
    /// calling thread in a fixed order, and bests are updated afterwards in
    /// particle order. Only if several particles fail in the same iteration is
    /// it unspecified whose error is returned.
    ///
    /// # Errors
    /// [`PsoError::InvalidSetting`] / [`PsoError::InvalidGuess`] before any
    /// evaluation; [`PsoError::Objective`] as soon as the objective fails.
    pub fn run<O>(&mut self, objective: &O) -> Result<PsoResult, PsoError<O::Error>>
    where
        O: Objective + Sync + ?Sized,
        O::Error: Send,
    {
        let d = self.bounds.dim();
        self.drive(|xs: &[f64], cs: &mut [f64]| {
            xs.par_chunks_exact(d)
                .zip(cs.par_iter_mut())
                .try_for_each(|(x, c)| {
                    *c = objective.cost(x)?;
                    Ok(())
                })
        })
    }

    /// Runs the swarm on the calling thread only (for objectives that are not
    /// `Sync`, or are too cheap to be worth distributing).
    ///
    /// # Errors
    /// As [`Solver::run`].
    pub fn run_sequential<O>(&mut self, objective: &O) -> Result<PsoResult, PsoError<O::Error>>
    where
        O: Objective + ?Sized,
    {
        let d = self.bounds.dim();
        self.drive(|xs: &[f64], cs: &mut [f64]| {
            for (x, c) in xs.chunks_exact(d).zip(cs.iter_mut()) {
                *c = objective.cost(x)?;
            }
            Ok(())
        })
    }

    fn check_guesses<E>(&self) -> Result<(), PsoError<E>> {
        let n = self.settings.particles;
        let d = self.bounds.dim();
        if self.guesses.len() > n {
            return Err(PsoError::InvalidGuess {
                index: n,
                problem: format!("{} guesses for {n} particles", self.guesses.len()),
            });
        }
        for (index, g) in self.guesses.iter().enumerate() {
            if g.len() != d {
                return Err(PsoError::InvalidGuess {
                    index,
                    problem: format!("has {} coordinates, the bounds have {d}", g.len()),
                });
            }
            let lo = self.bounds.lower();
            let hi = self.bounds.upper();
            if let Some(j) = (0..d).find(|&j| !(lo[j] <= g[j] && g[j] <= hi[j])) {
                return Err(PsoError::InvalidGuess {
                    index,
                    problem: format!(
                        "coordinate {j} = {} is outside [{}, {}]",
                        g[j], lo[j], hi[j]
                    ),
                });
            }
        }
        Ok(())
    }

    /// The algorithm; `eval(xs, cs)` writes the costs of the particles whose
    /// positions are the consecutive `d`-chunks of `xs` into `cs`.
    fn drive<E, Ev>(&mut self, mut eval: Ev) -> Result<PsoResult, PsoError<E>>
    where
        Ev: FnMut(&[f64], &mut [f64]) -> Result<(), E>,
    {
        let start = Instant::now();
        let s = self.settings;
        s.validate().map_err(PsoError::with_objective_error)?;
        self.check_guesses()?;

        let n = s.particles;
        let d = self.bounds.dim();
        let lo = self.bounds.lower();
        let hi = self.bounds.upper();
        let vmax: Vec<f64> = (0..d)
            .map(|j| match s.velocity_clamp {
                VelocityClamp::None => f64::INFINITY,
                VelocityClamp::Absolute(a) => a,
                VelocityClamp::RangeFraction(f) => f * (hi[j] - lo[j]),
            })
            .collect();
        let (w0, c1, c2) = s.variant.coefficients();
        let mut w = w0;
        let dist = s.random;
        let handling = s.bound_handling;
        let hypersphere = matches!(s.variant, Variant::Spso2011Hypersphere);
        let mut rng = ChaCha8Rng::seed_from_u64(s.seed);

        // --- initial swarm: per particle, d position draws, then its velocity draws.
        let mut x = vec![0.0; n * d];
        let mut v = vec![0.0; n * d];
        for i in 0..n {
            let xi = &mut x[i * d..(i + 1) * d];
            for j in 0..d {
                xi[j] = (lo[j] + (hi[j] - lo[j]) * rng.random::<f64>()).min(hi[j]);
            }
            if let Some(g) = self.guesses.get(i) {
                xi.copy_from_slice(g);
            }
            let vi = &mut v[i * d..(i + 1) * d];
            for j in 0..d {
                let vj = match s.initial_velocity {
                    InitialVelocity::Zero => 0.0,
                    InitialVelocity::Uniform => {
                        let a = if vmax[j].is_finite() {
                            vmax[j]
                        } else {
                            hi[j] - lo[j]
                        };
                        a * (2.0 * rng.random::<f64>() - 1.0)
                    }
                    InitialVelocity::HalfDifference => {
                        let y = lo[j] + (hi[j] - lo[j]) * rng.random::<f64>();
                        0.5 * (y - xi[j])
                    }
                };
                vi[j] = clamp_velocity(vj, vmax[j]);
            }
        }

        let mut cost = vec![0.0; n];
        eval(&x, &mut cost).map_err(PsoError::Objective)?;
        for c in &mut cost {
            if !c.is_finite() {
                *c = f64::INFINITY;
            }
        }
        let mut archive = s.archive.map(|a| Kept::new(a, lo, hi));
        if let Some(a) = archive.as_mut() {
            a.offer_rows(&x, &cost);
        }
        let mut pbest = x.clone();
        let mut pcost = cost.clone();
        let mut best = 0;
        for i in 1..n {
            if pcost[i] < pcost[best] {
                best = i;
            }
        }

        let max_evals = s.max_evaluations.unwrap_or(u64::MAX);
        let mut evaluations = n as u64;
        let mut iteration = 0usize;
        let mut history = s
            .record_history
            .then(|| Vec::with_capacity(s.max_iterations.saturating_add(1).min(1 << 16)));
        let mut deque = Vec::with_capacity(if matches!(s.topology, Topology::Global) {
            0
        } else {
            2 * n
        });
        let mut nbest = vec![
            0usize;
            if matches!(s.topology, Topology::Global) {
                0
            } else {
                n
            }
        ];
        let (mut centre, mut z) = if hypersphere {
            (vec![0.0; d], vec![0.0; d])
        } else {
            (Vec::new(), Vec::new())
        };
        let mut stall_count = 0usize;
        let mut chapter_fired = false;

        let stop_reason = loop {
            if let Some(h) = history.as_mut() {
                h.push(HistoryEntry {
                    iteration,
                    evaluations,
                    best_cost: pcost[best],
                });
            }
            let control = self.observer.observe(&IterationInfo {
                iteration,
                evaluations,
                best_cost: pcost[best],
                best_position: &pbest[best * d..(best + 1) * d],
                elapsed: start.elapsed(),
            });
            if s.target_cost.is_some_and(|t| pcost[best] <= t) {
                break StopReason::TargetCost;
            }
            if evaluations >= max_evals {
                break StopReason::MaxEvaluations;
            }
            if iteration >= s.max_iterations {
                break StopReason::MaxIterations;
            }
            if s.stall.is_some_and(|st| stall_count >= st.iterations) {
                break StopReason::Stall;
            }
            if chapter_fired {
                break StopReason::ChapterRule;
            }
            if control == Control::Stop {
                break StopReason::Observer;
            }

            // --- one iteration over the first `active` particles.
            if let Variant::LinearInertia { start, end, .. } = s.variant {
                let span = s.max_iterations.saturating_sub(1).max(1) as f64;
                w = start + (end - start) * (iteration as f64 / span).min(1.0);
            }
            let active = (max_evals - evaluations).min(n as u64) as usize;
            let ring = match s.topology {
                Topology::Global => None,
                Topology::Ring { neighbours } => Some(neighbours),
                Topology::GrowingRing { neighbours } => {
                    let full = (n / 2).max(neighbours);
                    let span = s.max_iterations.saturating_sub(1).max(1) as f64;
                    let frac = (iteration as f64 / span).min(1.0);
                    Some(neighbours + ((full - neighbours) as f64 * frac).round() as usize)
                }
            };
            if let Some(k) = ring {
                ring_bests(&pcost, k, &mut nbest[..active], &mut deque);
            }
            for i in 0..active {
                let nb = if ring.is_some() { nbest[i] } else { best };
                let xs = &mut x[i * d..(i + 1) * d];
                let vs = &mut v[i * d..(i + 1) * d];
                let ps = &pbest[i * d..(i + 1) * d];
                let ls = &pbest[nb * d..(nb + 1) * d];
                if hypersphere {
                    let own = nb == i;
                    let mut r2 = 0.0;
                    for j in 0..d {
                        let xj = xs[j];
                        let g = if own {
                            xj + 0.5 * c1 * (ps[j] - xj)
                        } else {
                            xj + (c1 * (ps[j] - xj) + c2 * (ls[j] - xj)) / 3.0
                        };
                        centre[j] = g;
                        r2 += (g - xj) * (g - xj);
                    }
                    ball_offset(&mut rng, r2.sqrt(), &mut z);
                    for j in 0..d {
                        let target = centre[j] + z[j];
                        let vj = clamp_velocity(w * vs[j] + (target - xs[j]), vmax[j]);
                        let (xn, vn) = handling.confine(xs[j] + vj, vj, lo[j], hi[j]);
                        xs[j] = xn;
                        vs[j] = vn;
                    }
                } else {
                    for j in 0..d {
                        let r1 = draw(&mut rng, dist);
                        let r2 = draw(&mut rng, dist);
                        let xj = xs[j];
                        let vj = clamp_velocity(
                            w * vs[j] + c1 * r1 * (ps[j] - xj) + c2 * r2 * (ls[j] - xj),
                            vmax[j],
                        );
                        let (xn, vn) = handling.confine(xj + vj, vj, lo[j], hi[j]);
                        xs[j] = xn;
                        vs[j] = vn;
                    }
                }
            }

            eval(&x[..active * d], &mut cost[..active]).map_err(PsoError::Objective)?;

            if let Some(a) = archive.as_mut() {
                a.offer_rows(&x[..active * d], &cost[..active]);
            }
            let previous = pcost[best];
            for i in 0..active {
                let c = if cost[i].is_finite() {
                    cost[i]
                } else {
                    f64::INFINITY
                };
                if c < pcost[i] {
                    pcost[i] = c;
                    pbest[i * d..(i + 1) * d].copy_from_slice(&x[i * d..(i + 1) * d]);
                    if c < pcost[best] {
                        best = i;
                    }
                }
            }
            iteration += 1;
            evaluations += active as u64;

            let change = relative_change(previous, pcost[best]);
            if let Some(st) = s.stall {
                if change < st.tolerance {
                    stall_count += 1;
                } else {
                    stall_count = 0;
                }
            }
            if s.chapter_stop.is_some_and(|tol| change < tol) {
                chapter_fired = true;
            }
        };

        Ok(PsoResult {
            best_position: pbest[best * d..(best + 1) * d].to_vec(),
            best_cost: pcost[best],
            iterations: iteration,
            evaluations,
            stop_reason,
            history,
            personal_bests: pbest
                .chunks_exact(d)
                .zip(&pcost)
                .map(|(position, &cost)| PersonalBest {
                    position: position.to_vec(),
                    cost,
                })
                .collect(),
            archive: archive.map(Kept::into_sorted).unwrap_or_default(),
            elapsed: start.elapsed(),
        })
    }
}

/// Convenience: [`Solver::new`]`(settings, bounds).run(objective)`, parallel
/// evaluation, no guesses, no observer.
///
/// # Errors
/// As [`Solver::run`].
pub fn minimize<O>(
    objective: &O,
    bounds: &Bounds,
    settings: &Settings,
) -> Result<PsoResult, PsoError<O::Error>>
where
    O: Objective + Sync + ?Sized,
    O::Error: Send,
{
    Solver::new(settings, bounds).run(objective)
}
