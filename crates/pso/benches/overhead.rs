//! Optimiser overhead per iteration: a run of 100 iterations of 40 particles
//! in 12-D on the trivially cheap objective `Σ x_j`, so that (almost) all of
//! the time is the optimiser's own bookkeeping and random numbers.
//!
//! ```text
//! cargo bench -p stewart-pso --bench overhead
//! ```
//!
//! Criterion reports the time of one whole run (initial swarm + 100
//! iterations); divide by 100 for the per-iteration overhead (the throughput
//! line reports iterations per second).

use std::hint::black_box;
use std::time::Duration;

use argmin::core::{CostFunction, Executor};
use argmin::solver::particleswarm::ParticleSwarm;
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use pso::{
    BoundHandling, Bounds, InitialVelocity, Settings, Solver, Topology, Variant, VelocityClamp,
};
use rand_xoshiro::Xoshiro256PlusPlus;
use rand_xoshiro::rand_core::SeedableRng;

const DIM: usize = 12;
const PARTICLES: usize = 40;
const ITERATIONS: usize = 100;

fn sum(x: &[f64]) -> f64 {
    x.iter().sum()
}

struct Sum;

impl CostFunction for Sum {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, p: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        Ok(sum(p))
    }
}

fn overhead(c: &mut Criterion) {
    let bounds = Bounds::uniform(DIM, -5.12, 5.12).expect("bounds");
    let base = Settings {
        particles: PARTICLES,
        max_iterations: ITERATIONS,
        seed: 1,
        ..Settings::default()
    };
    let ours = [
        ("ours Chapter (default settings)", base.clone()),
        (
            "ours Spso2011 global",
            Settings {
                variant: Variant::Spso2011,
                velocity_clamp: VelocityClamp::None,
                initial_velocity: InitialVelocity::HalfDifference,
                ..base.clone()
            },
        ),
        (
            "ours Spso2011 growing ring k=3, reflect",
            Settings {
                variant: Variant::Spso2011,
                topology: Topology::GrowingRing { neighbours: 3 },
                velocity_clamp: VelocityClamp::RangeFraction(0.1),
                bound_handling: BoundHandling::Reflect,
                initial_velocity: InitialVelocity::HalfDifference,
                ..base.clone()
            },
        ),
        (
            "ours Spso2011Hypersphere global",
            Settings {
                variant: Variant::Spso2011Hypersphere,
                velocity_clamp: VelocityClamp::None,
                initial_velocity: InitialVelocity::HalfDifference,
                ..base.clone()
            },
        ),
    ];

    let mut g = c.benchmark_group("overhead_12d_40p_100it");
    g.throughput(Throughput::Elements(ITERATIONS as u64))
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    for (name, s) in &ours {
        g.bench_function(format!("{name}, sequential"), |b| {
            b.iter(|| {
                Solver::new(s, &bounds)
                    .run_sequential(black_box(&sum))
                    .expect("run")
            })
        });
    }
    g.bench_function("ours Chapter (default settings), rayon", |b| {
        b.iter(|| {
            Solver::new(&ours[0].1, &bounds)
                .run(black_box(&sum))
                .expect("run")
        })
    });
    g.bench_function("argmin ParticleSwarm (defaults)", |b| {
        b.iter(|| {
            let solver = ParticleSwarm::new(
                (bounds.lower().to_vec(), bounds.upper().to_vec()),
                PARTICLES,
            )
            .with_rng_generator(Xoshiro256PlusPlus::seed_from_u64(1));
            Executor::new(Sum, solver)
                .configure(|st| st.max_iters(ITERATIONS as u64))
                .run()
                .expect("argmin run")
        })
    });
    g.finish();
}

mod group {
    //! The criterion group (the macro generates an undocumented `pub fn`).
    #![allow(missing_docs)]
    use super::*;
    criterion_group!(benches, overhead);
}
use group::benches;
criterion_main!(benches);
