//! Test functions shared by the integration tests.
#![allow(dead_code, unreachable_pub)]

use pso::PsoResult;

/// Σ x², minimum 0 at the origin.
pub fn sphere(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum()
}

/// Σ 100 (x_{j+1} − x_j²)² + (1 − x_j)², minimum 0 at (1, …, 1).
pub fn rosenbrock(x: &[f64]) -> f64 {
    x.windows(2)
        .map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2))
        .sum()
}

/// 10 d + Σ x² − 10 cos 2πx, minimum 0 at the origin, many local minima.
pub fn rastrigin(x: &[f64]) -> f64 {
    10.0 * x.len() as f64
        + x.iter()
            .map(|v| v * v - 10.0 * (2.0 * std::f64::consts::PI * v).cos())
            .sum::<f64>()
}

/// Bit patterns of everything in a result except the wall time.
#[allow(clippy::type_complexity)]
pub fn fingerprint(r: &PsoResult) -> (Vec<u64>, u64, usize, u64, Vec<u64>, Vec<u64>, Vec<u64>) {
    (
        r.best_position.iter().map(|v| v.to_bits()).collect(),
        r.best_cost.to_bits(),
        r.iterations,
        r.evaluations,
        r.history
            .as_ref()
            .map(|h| h.iter().map(|e| e.best_cost.to_bits()).collect())
            .unwrap_or_default(),
        r.personal_bests
            .iter()
            .flat_map(|p| p.position.iter().chain([&p.cost]).map(|v| v.to_bits()))
            .collect(),
        r.archive
            .iter()
            .flat_map(|p| p.position.iter().chain([&p.cost]).map(|v| v.to_bits()))
            .collect(),
    )
}
