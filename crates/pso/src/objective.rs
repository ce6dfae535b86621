//! The cost-function abstraction the swarm minimises.

use std::convert::Infallible;

/// A cost function over a box in `R^d`, to be **minimised**.
///
/// The solver calls [`Objective::cost`] once per particle and iteration with a
/// position slice of length [`Bounds::dim`](crate::Bounds::dim) that always lies
/// inside the bounds. A NaN or infinite cost (of either sign) is treated as the
/// worst possible cost, `+∞`; an `Err` aborts the run and is returned as
/// [`PsoError::Objective`](crate::PsoError::Objective).
///
/// Closures `Fn(&[f64]) -> f64` implement this trait directly (with
/// [`Infallible`] errors); wrap a closure returning `Result` in [`TryFn`].
pub trait Objective {
    /// The error the cost function can fail with.
    type Error;

    /// Cost of the candidate `x`; lower is better.
    fn cost(&self, x: &[f64]) -> Result<f64, Self::Error>;
}

impl<F> Objective for F
where
    F: Fn(&[f64]) -> f64,
{
    type Error = Infallible;

    fn cost(&self, x: &[f64]) -> Result<f64, Infallible> {
        Ok(self(x))
    }
}

/// Adapter that turns a fallible closure `Fn(&[f64]) -> Result<f64, E>` into an
/// [`Objective`] with `Error = E`.
///
/// ```
/// use pso::{Objective, TryFn};
/// let f = TryFn(|x: &[f64]| if x[0] < 0.0 { Err("negative") } else { Ok(x[0]) });
/// assert_eq!(f.cost(&[2.0]), Ok(2.0));
/// assert_eq!(f.cost(&[-1.0]), Err("negative"));
/// ```
#[derive(Clone, Copy, Debug)]
pub struct TryFn<F>(pub F);

impl<F, E> Objective for TryFn<F>
where
    F: Fn(&[f64]) -> Result<f64, E>,
{
    type Error = E;

    fn cost(&self, x: &[f64]) -> Result<f64, E> {
        (self.0)(x)
    }
}
