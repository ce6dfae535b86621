//! Solve time of the jerk-limited minimum-time parametrisation (`topp::jerk::solve`) on
//! the problem of `benches/solve.rs` (`benches/common/mod.rs`: 30 two-sided constraints
//! per point shaped like a Stewart platform's, a speed bound per point, rest to rest),
//! with a jerk bound on the six quantities of the first six acceleration-like rows, built
//! as `planner::retime` builds a leg's: `q' = a`, `q'' = b` of the row and `q'''` by
//! central differences of `b` over the grid (one-sided at the ends). 200 and 1000 grid
//! intervals; each solve is a handful of conic (`clarabel`) steps, so the sample size is
//! the smallest criterion takes.
//!
//! ```text
//! cargo bench -p stewart-topp --bench jerk -- --warm-up-time 1 --measurement-time 3
//! ```
#![allow(missing_docs)]

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use topp::jerk::{JerkOptions, ThirdOrder};
#[path = "common/mod.rs"]
mod common;
use common::problem;

/// Jerk bound of the benchmark, in the units of the acceleration-like rows (limits 1–1.5
/// per unit time²; the unlimited optimum takes 1.18 s on 200 intervals, 1.17 s on 1000):
/// it binds (the jerk-limited time is 4.3 % and 1.9 % above the unlimited one, no final
/// slow-down), a price like that of `J = 20` m/s³ on the planner's `time` path
/// (+1.9–2.5 %, docs/log/planner.md "Jerk limit").
const JERK: f64 = 20.0;

/// Quantities with a jerk bound: rows `0..LEGS` of every grid point.
const LEGS: usize = 6;

fn third_order(p: &topp::Problem) -> Vec<ThirdOrder> {
    let grid = p.grid();
    let n = grid.len() - 1;
    let b = |i: usize, k: usize| p.constraints(i)[k].b;
    let mut out = Vec::with_capacity((n + 1) * LEGS);
    for i in 0..=n {
        let (lo, hi) = (i.saturating_sub(1), (i + 1).min(n));
        for k in 0..LEGS {
            let row = p.constraints(i)[k];
            out.push(ThirdOrder {
                d1: row.a,
                d2: row.b,
                d3: (b(hi, k) - b(lo, k)) / (grid[hi] - grid[lo]),
                limit: JERK,
            });
        }
    }
    out
}

fn bench(c: &mut Criterion) {
    let opts = topp::Options::default();
    let jopts = JerkOptions::default();
    let mut group = c.benchmark_group("jerk");
    group.sample_size(10);
    for n in [200, 1000] {
        let p = problem(n);
        let third = third_order(&p);
        let s = topp::jerk::solve(&p, &third, &opts, &jopts).expect("feasible");
        assert!(s.total_time.is_finite() && s.total_time >= s.time_optimal);
        eprintln!(
            "jerk {n} intervals: T = {:.4} (unlimited {:.4}, +{:.1} %), {} steps, slowdown {:.4}, max jerk ratio {:.4}",
            s.total_time,
            s.time_optimal,
            100.0 * (s.total_time / s.time_optimal - 1.0),
            s.iterations,
            s.slowdown,
            s.max_jerk_ratio
        );
        group.bench_function(format!("jerk_{n}_intervals_30_constraints_6_jerk"), |b| {
            b.iter(|| {
                black_box(
                    topp::jerk::solve(black_box(&p), &third, &opts, &jopts).expect("feasible"),
                )
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
