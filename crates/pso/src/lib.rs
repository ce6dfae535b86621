//! A generic, deterministic particle swarm optimiser (PSO).
//!
//! It implements the velocity and position updates of the chapter's
//! **Eqs. 32–33** ([`Variant::Chapter`]):
//!
//! ```text
//! v_pj ← v_pj + c1 r1 (pbest_pj − x_pj) + c2 r2 (gbest_j − x_pj)     (32)
//! x_pj ← x_pj + v_pj                                                 (33)
//! ```
//!
//! with `c1 = c2 = 1.5`, no inertia, `|v_pj| ≤ 0.8`, 40 particles and at
//! most 350 iterations ([`Settings::default`]), plus SPSO-2011-style variants,
//! an lbest ring topology, reflecting bounds and several stopping rules.
//!
//! The crate knows nothing about robots, splines or trajectories: it minimises
//! any [`Objective`] over a box ([`Bounds`]) in `R^d`.
//!
//! * **Deterministic:** for a given [`Settings::seed`] results are
//!   bit-identical between runs, between [`Solver::run`] (parallel, rayon) and
//!   [`Solver::run_sequential`], and whatever the number of rayon threads:
//!   random numbers are drawn on the calling thread in a fixed order, costs
//!   are evaluated (possibly in parallel) into a buffer, and bests are updated
//!   afterwards in particle order.
//! * **Robust:** NaN and infinite costs count as `+∞` (worst), so the best
//!   reported is never NaN; an objective error aborts the run as
//!   [`PsoError::Objective`]; invalid settings are rejected before any
//!   evaluation.
//! * Every evaluated point lies inside the bounds.
//!
//! See `docs/pso.md` in the repository for the equations of every variant,
//! the random-number order and a comparison with argmin.
//!
//! # Example
//!
//! ```
//! use pso::{Bounds, Settings, Solver, StopReason, Stall};
//!
//! // 5-D sphere, minimum 0 at the origin.
//! let sphere = |x: &[f64]| x.iter().map(|v| v * v).sum::<f64>();
//! let bounds = Bounds::uniform(5, -5.12, 5.12)?;
//! let settings = Settings {
//!     seed: 7,
//!     stall: Some(Stall { iterations: 50, tolerance: 1e-9 }),
//!     ..Settings::default() // the chapter: 40 particles, 350 iterations, Eqs. 32–33
//! };
//! let result = Solver::new(&settings, &bounds)
//!     .initial_guess(vec![1.0; 5]) // e.g. a straight-line path in the planner
//!     .run(&sphere)?;
//! assert!(result.best_cost < 1.0); // never worse than the guess (cost 5)
//! assert!(bounds.contains(&result.best_position));
//! assert!(matches!(result.stop_reason, StopReason::MaxIterations | StopReason::Stall));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Recommended settings
//!
//! The configuration that did best in the comparison of `docs/pso.md`
//! (SPSO-2011 coefficients, a ring that grows into gbest, a velocity limit of
//! a tenth of each range, reflecting walls), at the chapter's budget:
//!
//! ```
//! use pso::{BoundHandling, Bounds, InitialVelocity, Settings, Solver, Topology, Variant,
//!           VelocityClamp};
//!
//! let settings = Settings {
//!     variant: Variant::Spso2011,
//!     topology: Topology::GrowingRing { neighbours: 3 },
//!     velocity_clamp: VelocityClamp::RangeFraction(0.1),
//!     initial_velocity: InitialVelocity::HalfDifference,
//!     bound_handling: BoundHandling::Reflect,
//!     seed: 42,
//!     ..Settings::default() // 40 particles × 350 iterations
//! };
//! let rosenbrock = |x: &[f64]| {
//!     x.windows(2)
//!         .map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2))
//!         .sum::<f64>()
//! };
//! let bounds = Bounds::uniform(12, -5.0, 5.0)?;
//! // A cheap objective: evaluating on the calling thread beats rayon.
//! let result = Solver::new(&settings, &bounds).run_sequential(&rosenbrock)?;
//! assert!(result.best_cost < 10.0); // 20 seeds: median 3.8, worst 5.4
//! assert_eq!(result.evaluations, 40 * 351);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod archive;
mod bounds;
mod error;
mod objective;
mod observe;
mod settings;
mod solver;

pub use archive::Archive;
pub use bounds::{BoundHandling, Bounds};
pub use error::PsoError;
pub use objective::{Objective, TryFn};
pub use observe::{
    Control, ControlFn, HistoryEntry, IterationInfo, NoObserver, Observer, PersonalBest, PsoResult,
    StopReason,
};
pub use settings::{
    InitialVelocity, RandomDistribution, SPSO2011_ACCELERATION, SPSO2011_INERTIA, Settings, Stall,
    Topology, Variant, VelocityClamp,
};
pub use solver::{Solver, minimize};
