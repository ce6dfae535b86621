//! The uniform cubic B-spline basis in matrix form (Eqs. 26–28).

use serde::{Deserialize, Serialize};

/// The basis matrix `N` of Eq. 27, so that on a segment `x(u) = U N X̂_i`
/// with `U = [u³ u² u 1]`.
///
/// The factor `1/6` is already applied.
pub const BASIS_MATRIX: [[f64; 4]; 4] = [
    [-1.0 / 6.0, 3.0 / 6.0, -3.0 / 6.0, 1.0 / 6.0],
    [3.0 / 6.0, -6.0 / 6.0, 3.0 / 6.0, 0.0],
    [-3.0 / 6.0, 0.0, 3.0 / 6.0, 0.0],
    [1.0 / 6.0, 4.0 / 6.0, 1.0 / 6.0, 0.0],
];

/// Which derivative with respect to time is wanted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Derivative {
    /// `x(t)`, order 0.
    Position,
    /// `ẋ(t)`, order 1.
    Velocity,
    /// `ẍ(t)`, order 2.
    Acceleration,
    /// `x⃛(t)`, order 3 (piecewise constant).
    Jerk,
}

impl Derivative {
    /// All four derivatives, lowest order first.
    pub const ALL: [Derivative; 4] = [
        Derivative::Position,
        Derivative::Velocity,
        Derivative::Acceleration,
        Derivative::Jerk,
    ];

    /// The order of the derivative (0 for position … 3 for jerk).
    pub fn order(self) -> u32 {
        match self {
            Derivative::Position => 0,
            Derivative::Velocity => 1,
            Derivative::Acceleration => 2,
            Derivative::Jerk => 3,
        }
    }

    /// The factor `1/Δt^order` that turns a `u`-derivative into a `t`-derivative.
    pub fn time_scale(self, dt: f64) -> f64 {
        match self {
            Derivative::Position => 1.0,
            Derivative::Velocity => 1.0 / dt,
            Derivative::Acceleration => 1.0 / (dt * dt),
            Derivative::Jerk => 1.0 / (dt * dt * dt),
        }
    }
}

/// The monomial row `U = [u³ u² u 1]` or its `u`-derivative:
/// `U' = [3u² 2u 1 0]`, `U'' = [6u 2 0 0]`, `U''' = [6 0 0 0]`.
pub fn monomial_row(u: f64, d: Derivative) -> [f64; 4] {
    match d {
        Derivative::Position => [u * u * u, u * u, u, 1.0],
        Derivative::Velocity => [3.0 * u * u, 2.0 * u, 1.0, 0.0],
        Derivative::Acceleration => [6.0 * u, 2.0, 0.0, 0.0],
        Derivative::Jerk => [6.0, 0.0, 0.0, 0.0],
    }
}

/// The four basis weights `U⁽ᵈ⁾ N` at parameter `u`, i.e. the weights of the
/// segment's control points `x̂_{i−1}, x̂_i, x̂_{i+1}, x̂_{i+2}`.
///
/// These are derivatives with respect to `u`; divide by `Δt^order` (see
/// [`Derivative::time_scale`]) for time derivatives. For
/// [`Derivative::Position`] and `u ∈ [0, 1]` the weights are non-negative and
/// sum to 1; for every higher derivative they sum to 0.
pub fn basis_weights(u: f64, d: Derivative) -> [f64; 4] {
    let row = monomial_row(u, d);
    let mut w = [0.0; 4];
    for (c, wc) in w.iter_mut().enumerate() {
        *wc = row[0] * BASIS_MATRIX[0][c]
            + row[1] * BASIS_MATRIX[1][c]
            + row[2] * BASIS_MATRIX[2][c]
            + row[3] * BASIS_MATRIX[3][c];
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Closed forms of the uniform cubic B-spline blending functions, written
    /// out by hand (independent of the matrix product).
    fn closed_form(u: f64) -> [f64; 4] {
        let v = 1.0 - u;
        [
            v * v * v / 6.0,
            (3.0 * u * u * u - 6.0 * u * u + 4.0) / 6.0,
            (-3.0 * u * u * u + 3.0 * u * u + 3.0 * u + 1.0) / 6.0,
            u * u * u / 6.0,
        ]
    }

    #[test]
    fn matrix_product_matches_closed_form() {
        for k in 0..=20 {
            let u = f64::from(k) / 20.0;
            let w = basis_weights(u, Derivative::Position);
            let c = closed_form(u);
            for j in 0..4 {
                // Both are a handful of flops on numbers <= 1: a few ulp.
                assert!((w[j] - c[j]).abs() < 1e-15, "u={u} j={j}");
            }
        }
    }

    #[test]
    fn knot_values_are_the_textbook_ones() {
        // At u = 0 the weights are (1, 4, 1, 0)/6 and at u = 1 (0, 1, 4, 1)/6.
        let w0 = basis_weights(0.0, Derivative::Position);
        let w1 = basis_weights(1.0, Derivative::Position);
        let e0 = [1.0 / 6.0, 4.0 / 6.0, 1.0 / 6.0, 0.0];
        let e1 = [0.0, 1.0 / 6.0, 4.0 / 6.0, 1.0 / 6.0];
        for j in 0..4 {
            assert!((w0[j] - e0[j]).abs() < 1e-15);
            assert!((w1[j] - e1[j]).abs() < 1e-15);
        }
        // Velocity at the knots: (−1, 0, 1, 0)/2 and (0, −1, 0, 1)/2.
        let v0 = basis_weights(0.0, Derivative::Velocity);
        let v1 = basis_weights(1.0, Derivative::Velocity);
        let f0 = [-0.5, 0.0, 0.5, 0.0];
        let f1 = [0.0, -0.5, 0.0, 0.5];
        for j in 0..4 {
            assert!((v0[j] - f0[j]).abs() < 1e-15);
            assert!((v1[j] - f1[j]).abs() < 1e-15);
        }
        // Acceleration at the knots: (1, −2, 1, 0) and (0, 1, −2, 1).
        let a0 = basis_weights(0.0, Derivative::Acceleration);
        let a1 = basis_weights(1.0, Derivative::Acceleration);
        let g0 = [1.0, -2.0, 1.0, 0.0];
        let g1 = [0.0, 1.0, -2.0, 1.0];
        for j in 0..4 {
            assert!((a0[j] - g0[j]).abs() < 1e-15);
            assert!((a1[j] - g1[j]).abs() < 1e-15);
        }
        // Jerk is constant: (−1, 3, −3, 1).
        assert_eq!(basis_weights(0.3, Derivative::Jerk), [-1.0, 3.0, -3.0, 1.0]);
    }

    #[test]
    fn derivative_weights_sum_to_zero() {
        for k in 0..=10 {
            let u = f64::from(k) / 10.0;
            for d in &Derivative::ALL[1..] {
                let s: f64 = basis_weights(u, *d).iter().sum();
                assert!(s.abs() < 1e-14, "u={u} d={d:?} sum={s}");
            }
        }
    }
}
